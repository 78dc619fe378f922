"""Render one run's report, or a comparison of several, as one self-contained HTML page."""

from __future__ import annotations

import io
import multiprocessing
import os
import re
import signal
from collections.abc import Collection, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import yaml
from diffobs.core import run_file
from jinja2 import Environment, PackageLoader, select_autoescape

from ..compare.ranking import ranking_of
from ..compare.run_styles import observer_text
from ..index.index_links import back_link
from ..read.describe import monte_carlo_plan
from ..read.runfile import RunFile, run_label
from ..style import COLUMN_WIDTH, PAPER_RC
from .chosen import chosen_values, unused_keys
from .diagnostics import diagnostics_of, has_truth, truth_note
from .estimators import estimator_rows, mc_consistency_rows, spread_rows
from .figure_set import page_figures_for
from .metrics import SignalMetrics, is_monte_carlo, mc_final_stats, run_metrics, velocity_error_fit
from .notes import is_paper, slips_for

SVG_HEAD = re.compile(r"^.*?(?=<svg)", re.S)


@dataclass(frozen=True)
class RenderedFigure:
    key: str
    number: str
    caption: str
    paper: bool
    svg: str
    wide: bool = False  # wider than a column (small multiples): the page gives it its width
    section: str = "figures"  # the page's section it is drawn in (FigureDef.section)


def render_figures(
    runs: Sequence[RunFile],
    figures_dir: Path | None = None,
    fmt: str = "pdf",
    keys: Collection[str] | None = None,
) -> list[RenderedFigure]:
    """Every figure of ``runs`` as inline SVG (and saved to ``figures_dir``), in page order;
    a figure with nothing drawn in it is left out. ``keys``: only the figures of these keys
    (an experiment's index draws a few of each comparison).

    The figures are drawn by a pool of forked processes, one per core: each figure is
    independent, and drawing is most of a report's time. The runs reach the workers by the
    fork, not by pickling; the SVG text comes back.
    """
    global _JOB
    names = [run_label(run, runs) for run in runs]
    definitions = [d for d in page_figures_for(runs) if keys is None or d.key in keys]
    workers = min(len(definitions), os.cpu_count() or 1)
    _JOB = (runs, names, definitions, figures_dir, fmt)
    try:
        if workers < 2:
            rendered = [_render(i) for i in range(len(definitions))]
        else:
            context = multiprocessing.get_context("fork")
            with ProcessPoolExecutor(workers, mp_context=context, initializer=_quiet) as pool:
                rendered = list(pool.map(_render, range(len(definitions))))
        return [figure for figure in rendered if figure is not None]
    finally:
        _JOB = None


_JOB = None  # what render_figures is drawing, for the forked workers


def _quiet() -> None:
    """In a worker: Ctrl-C is the parent's to handle."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _render(i: int) -> RenderedFigure | None:
    runs, names, definitions, figures_dir, fmt = _JOB
    definition = definitions[i]
    with matplotlib.rc_context({**PAPER_RC, "svg.hashsalt": f"diffobs-{definition.key}"}):
        fig = definition.build(runs, names)
        if not any(ax.has_data() for ax in fig.axes):
            return None  # e.g. Fig. 1 of runs without noise
        buffer = io.StringIO()
        # the same run, the same page; a wide figure (small multiples) is laid out to its
        # width and saved as laid out, not cropped: cropping draws it once more
        # (``bbox_inches=None`` is the rc's "tight"; "standard" is no crop)
        wide = fig.get_figwidth() > COLUMN_WIDTH
        with matplotlib.rc_context({"savefig.bbox": "standard"} if wide else {}):
            fig.savefig(buffer, format="svg", metadata={"Date": None})
        if figures_dir is not None:
            figures_dir.mkdir(parents=True, exist_ok=True)
            fig.savefig(
                figures_dir / f"{definition.key}.{fmt}",
                format=fmt,
                **({"dpi": 300} if fmt == "png" else {}),
            )
    return RenderedFigure(
        definition.key,
        definition.number,
        definition.caption,
        definition.paper,
        SVG_HEAD.sub("", buffer.getvalue(), 1),
        wide,
        definition.section,
    )


def inline_svg(fig) -> str:
    """``fig`` as SVG text for a page (no date, no XML head), the figure closed."""
    buffer = io.StringIO()
    fig.savefig(buffer, format="svg", metadata={"Date": None})
    matplotlib.pyplot.close(fig)
    return SVG_HEAD.sub("", buffer.getvalue(), 1)


def page_environment() -> Environment:
    env = Environment(
        loader=PackageLoader("diffobs.reports", "templates"),
        autoescape=select_autoescape(["html"], default=True),
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["num"] = _num
    env.filters["seconds"] = lambda v: "—" if v is None else f"{v:.3f} s"
    return env


def _num(value: float | None, digits: int = 3) -> str:
    if value is None:
        return "—"
    return f"{value:.{digits}g}"


def render_report(
    runs: Sequence[RunFile],
    out: Path,
    figures_dir: Path | None = None,
    fmt: str = "pdf",
    coming: Collection[Path] = (),
) -> Path:
    """Write the page for ``runs`` (one → a run report, several → a comparison) to ``out``;
    it links back to its folder's index, or one of ``coming``
    (:func:`..index.index_links.back_link`)."""
    figures = render_figures(runs, figures_dir, fmt)
    metrics: list[list[SignalMetrics]] = [run_metrics(run) for run in runs]
    entries = [
        {
            "run": run,
            "label": run_label(run, runs).replace(r"\$", "$"),
            "observer": observer_text(run),
            "metrics": m,
            "fit": velocity_error_fit(run) if is_paper(run) else None,  # eq. (13): the paper's
            "paper": is_paper(run),
            "spec_yaml": yaml.safe_dump(run.spec, sort_keys=False, allow_unicode=True),
            "chosen": chosen_values(run),
            "unused": unused_keys(run),
            "checks": run.summary.get("checks", []),
            "not_judged": run.summary.get("not_judged", []),
            # a Monte Carlo statistics file: its runs and its final-tick statistics
            "mc": monte_carlo_plan(run) if is_monte_carlo(run) else None,
            "mc_stats": mc_final_stats(run) if is_monte_carlo(run) else [],
        }
        for run, m in zip(runs, metrics, strict=True)
    ]
    measured = [e for e in entries if e["metrics"]]  # an MC file has no single-run metrics
    labels = [e["label"] for e in entries]
    singles = [(r, label) for r, label in zip(runs, labels, strict=True) if not is_monte_carlo(r)]
    several = [(r, label) for r, label in zip(runs, labels, strict=True) if is_monte_carlo(r)]
    estimators = estimator_rows(*zip(*singles, strict=True)) if singles else []
    filters = any(e.nis is not None or e.nees is not None for e in estimators)
    single = len(runs) == 1
    context = {  # one run's page shows the estimators table for a filter's NIS and NEES
        "estimators": estimators if len(runs) > 1 or filters else [],
        "spread": spread_rows(*zip(*several, strict=True)) if several else [],
        "mc_consistency": mc_consistency_rows(*zip(*several, strict=True)) if several else [],
        "runs": entries,
        "metric_runs": measured,
        "figures": [f for f in figures if f.section == "figures"],
        "diagnostic_figures": [f for f in figures if f.section == "diagnostics"],
        # judged without a truth: one run's diagnostics, or the ranking of several
        "diagnostics": diagnostics_of(runs[0], labels[0]) if single else None,
        "ranking": None if single else ranking_of(runs, labels),
        "truth_note": truth_note(runs, labels),
        "lead_with_diagnostics": not any(has_truth(run) for run in runs),
        "signals": _common([e["metrics"] for e in measured]) if measured else [],
        "chosen": _chosen_groups(entries),
        "slips": slips_for(runs),  # about the paper's observer: its runs' pages alone
        "paper_fits": any(is_paper(run) for run in runs),  # the ρ, m of eq. (13)
        "comparison": len(runs) > 1,
        "monte_carlo": any(e["mc"] for e in entries),
        "back_link": back_link(out, coming),
    }
    with run_file(out) as stream:  # streamed: no copy of the whole page
        for text in page_environment().get_template("report.html").generate(**context):
            stream.write(text.encode("utf-8"))
    return out


def _chosen_groups(entries: list[dict]) -> list[dict]:
    """The runs' chosen values, once for each set of runs that used the same ones."""
    groups: dict[tuple, dict] = {}
    for e in entries:
        key = (tuple(e["chosen"]), tuple(e["unused"]))
        if e["chosen"] or e["unused"]:
            group = groups.setdefault(key, {"labels": [], "chosen": e["chosen"]})
            group["labels"].append(e["label"])
            group["unused"] = e["unused"]
    return list(groups.values())


def _common(metrics: list[list[SignalMetrics]]) -> list[str]:
    names = [m.name for m in metrics[0]]
    return [n for n in names if all(any(m.name == n for m in ms) for ms in metrics)]
