"""diffobs.reports: reading runs back from MCAP, figures and the HTML report."""

from .describe import describe_run
from .runfile import RunFile, open_run

__all__ = ["RunFile", "describe_run", "open_run"]
