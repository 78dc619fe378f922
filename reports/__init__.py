"""diffobs.reports: reading runs back from MCAP, figures and the HTML report."""

from .describe import describe_run
from .paths import default_report_path
from .runfile import RunFile, open_run

__all__ = ["RunFile", "default_report_path", "describe_run", "open_run", "render_report"]


def render_report(*args, **kwargs):
    """See :func:`diffobs.reports.html.render_report` (imported on use: matplotlib is heavy)."""
    from .html import render_report as render

    return render(*args, **kwargs)
