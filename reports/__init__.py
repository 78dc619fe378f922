"""diffobs.reports: reading runs back from MCAP, figures and the HTML pages, one sub-package a
page (read/, run_page/, compare/, monte_carlo/, index/, studies/, foxglove/; docs/design.md
§Layout)."""

from .read.describe import describe_run
from .read.paths import default_report_path
from .read.runfile import RunFile, open_run

__all__ = [
    "RunFile", "default_report_path", "describe_run", "open_run", "render_identify",
    "render_report",
]  # fmt: skip


def render_report(*args, **kwargs):
    """See :func:`diffobs.reports.run_page.html.render_report` (imported on use: matplotlib is
    heavy)."""
    from .run_page.html import render_report as render

    return render(*args, **kwargs)


def render_identify(*args, **kwargs):
    """See :func:`diffobs.reports.studies.identify_page.render_identify` (matplotlib: on use)."""
    from .studies.identify_page import render_identify as render

    return render(*args, **kwargs)
