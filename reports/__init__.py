"""diffobs.reports: reading runs back from MCAP, figures and the HTML report."""

from .describe import describe_run
from .paths import default_report_path
from .runfile import RunFile, open_run

__all__ = [
    "RunFile", "default_report_path", "describe_run", "open_run", "render_identify",
    "render_report",
]  # fmt: skip


def render_report(*args, **kwargs):
    """See :func:`diffobs.reports.html.render_report` (imported on use: matplotlib is heavy)."""
    from .html import render_report as render

    return render(*args, **kwargs)


def render_identify(*args, **kwargs):
    """See :func:`diffobs.reports.identify_page.render_identify` (matplotlib: on use)."""
    from .identify_page import render_identify as render

    return render(*args, **kwargs)
