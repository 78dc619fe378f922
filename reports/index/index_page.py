"""An experiment's index page (``diffobs report DIR``, DIR an experiment's folder): what the
experiment is (its name, description and spec as written), a sortable table of every run of
its ``index.json`` (variant, swept and drawn values, status, each check with its value, the
headline metrics with their units), each run linked to its page, and the comparison figures
of the whole experiment grouped as a reader compares them: the variants at each sweep point,
each variant along the sweep, the Monte Carlo's bands. docs/design.md §Index pages.

The figures are the report's own (:func:`~..run_page.html.render_figures`), a few of each comparison
(:data:`INDEX_FIGURES`); every figure of a run is on its page.
"""

from __future__ import annotations

import json
from collections.abc import Collection
from dataclasses import dataclass, field
from pathlib import Path

from diffobs.core import UNITS, InputFileError, outcome_counts, row_outcome, write_whole

from ..compare.page_runs import open_for_page
from ..read.describe import monte_carlo_plan
from ..read.runfile import open_run
from ..run_page.html import RenderedFigure, page_environment, render_figures
from .claims import comparator
from .index_links import INDEX, back_link

# The metrics of the table: (signal, statistic, its words); a column is shown when a row has it.
HEADLINE = (
    ("v_bar", "late_rms", "v̄ late RMS"),
    ("omega_bar", "late_rms", "ω̄ late RMS"),
    ("x_err", "final", "x̃ final"),
    ("y_err", "final", "ỹ final"),
    ("theta_err", "final", "θ̃ final"),
)
# The figures of each comparison on the index: the velocity errors (open loop Fig. 2, closed
# loop Figs. 3 and 5) and their log plot; of a Monte Carlo its bands and its late RMS.
INDEX_FIGURES = frozenset({
    "fig2_velocity_errors", "fig3_position_errors", "fig5_velocity_errors", "figA2_log_errors",
    "fig2_velocity_errors_mc", "fig3_position_errors_mc", "fig5_velocity_errors_mc",
    "figA6_mc_late_rms",
})  # fmt: skip
CHECKS = "checks (value, bound)"
MAX_ROWS = 500  # rows of the table at most (a large Monte Carlo: index.csv has them all)


@dataclass
class Group:
    """Runs compared on the index: a heading, what they share, their files."""

    title: str
    note: str
    paths: list[Path]
    figures: list[RenderedFigure] = field(default_factory=list)


def read_index(folder: Path) -> dict:
    """``folder/index.json`` as written by ``diffobs run`` (its runs, spec name, seed)."""
    path = folder / "index.json"
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
        rows = document["runs"]
        if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
            raise TypeError("runs is not a list of rows")
    except FileNotFoundError:
        raise InputFileError(str(folder), "no index.json: not an experiment's folder") from None
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputFileError(str(path), f"not an experiment's index ({exc})") from None
    return document


def run_files(folder: Path, document: dict) -> list[Path]:
    """The run files the index lists that exist, the Monte Carlo's statistics file last."""
    names = [str(r.get("file") or "") for r in document["runs"]]
    names += [str(document["statistics"])] if document.get("statistics") else []
    return [folder / n for n in dict.fromkeys(names) if n and (folder / n).is_file()]


def _number(value) -> str:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return str(value)
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def table(folder: Path, rows: list[dict]) -> tuple[list[dict], list[dict]]:
    """The table's columns (``{"label", "unit", "numeric"}``) and one dict a run."""
    keys = list(dict.fromkeys(k for r in rows for k in r.get("overrides") or {}))
    metrics = [
        (signal, stat, words)
        for signal, stat, words in HEADLINE
        if any((r.get("metrics") or {}).get(signal, {}).get(stat) is not None for r in rows)
    ]
    columns = [{"label": "#", "numeric": True}, {"label": "run", "numeric": False}]
    columns += [{"label": k, "numeric": True} for k in keys]
    columns += [{"label": "status", "numeric": False}]
    if any(r.get("checks") for r in rows):
        columns += [{"label": CHECKS, "numeric": True}]
    columns += [
        {"label": words, "unit": UNITS.get(signal, "1"), "numeric": True}
        for signal, _, words in metrics
    ]
    out = []
    for n, r in enumerate(rows[:MAX_ROWS], 1):
        file = str(r.get("file") or "")
        page = Path(file).with_suffix(".html").name if file else ""
        overrides = r.get("overrides") or {}
        status = str(r.get("status", "?"))
        if status not in ("ok", "not-run", "pending") and r.get("t_end") is not None:
            status += f" at {_number(float(r['t_end']))} s"
        checks = [
            {
                "passed": bool(c.get("passed")),
                "name": str(c.get("name", "")),
                "value": "—" if c.get("value") is None else _number(float(c["value"])),
                "bound": f"{comparator(c)} {_number(c['threshold'])}"
                if c.get("threshold") is not None
                else "",
                "detail": str(c.get("detail", "")),
            }
            for c in r.get("checks") or []
        ]
        values = [(r.get("metrics") or {}).get(s, {}).get(stat) for s, stat, _ in metrics]
        out.append(
            {
                "n": n,
                "variant": str(r.get("variant", "")),
                "file": file,
                "href": page if page and (folder / page).is_file() else "",
                "keys": [
                    (_number(overrides[k]), overrides[k]) if k in overrides else ("", "")
                    for k in keys
                ],
                "status": status,
                "outcome": row_outcome(r).replace(" ", "-"),
                "checks": checks,
                "checks_passed": int(r.get("checks_passed", 0)),
                "checks_total": int(r.get("checks_total", 0)),
                "metrics": [("—", "") if v is None else (f"{v:.3g}", v) for v in values],
            }
        )
    return columns, out


def groups(folder: Path, document: dict) -> list[Group]:
    """The comparisons of the index: a Monte Carlo's statistics file alone; the variants
    together (at each sweep point, if swept); each variant along its sweep."""
    statistics = folder / str(document.get("statistics") or "")
    if document.get("statistics") and statistics.is_file():
        return [
            Group("The Monte Carlo's bands", f"over its {len(document['runs'])} runs", [statistics])
        ]
    rows = [r for r in document["runs"] if r.get("file") and (folder / r["file"]).is_file()]
    keys = list(dict.fromkeys(k for r in rows for k in r.get("overrides") or {}))
    variants = list(dict.fromkeys(str(r.get("variant")) for r in rows))
    out = []
    if not keys:
        if len(rows) > 1:
            paths = [folder / r["file"] for r in rows]
            out.append(Group("The variants", f"{len(rows)} runs", paths))
        return out

    def point(r: dict) -> tuple:
        return tuple((k, (r.get("overrides") or {}).get(k)) for k in keys)

    if len(variants) > 1:
        for at in dict.fromkeys(point(r) for r in rows):
            same = [folder / r["file"] for r in rows if point(r) == at]
            where = ", ".join(f"{k} = {_number(v)}" for k, v in at)
            if len(same) > 1:
                out.append(Group(f"The variants at {where}", f"{len(same)} runs", same))
    for variant in variants:
        along = [folder / r["file"] for r in rows if str(r.get("variant")) == variant]
        if len(along) > 1:
            title = f"{variant} over {', '.join(keys)}"
            out.append(Group(title, f"{len(along)} runs", along))
    return out


def draw(group: Group) -> Group:
    """``group`` with its figures drawn (its runs opened for them, then let go)."""
    runs = open_for_page(group.paths)
    group.figures = render_figures(runs, keys=INDEX_FIGURES)
    return group


def render_experiment_index(folder: Path, coming: Collection[Path] = (), on_group=None) -> Path:
    """Write ``folder/index.html`` for the experiment of ``folder/index.json``; it links back
    to the index above it if that exists or is in ``coming``. ``on_group()`` is called after
    each comparison is drawn."""
    document = read_index(folder)
    files = run_files(folder, document)
    # the spec as the runs recorded it (a Monte Carlo's: its statistics file, listed last)
    first = open_run(files[-1] if document.get("statistics") else files[0]) if files else None
    spec = first.spec if first else {}
    own = str(document.get("file", ""))
    # the experiment's own file first, then what it extends, nearest first
    sources = sorted(reversed(first.sources if first else ()), key=lambda s: s[0] != own)
    overrides = first.spec_record.get("overrides", "[]") if first else "[]"
    mc = monte_carlo_plan(first) if first is not None and document.get("statistics") else None
    del first
    columns, rows = table(folder, document["runs"])
    drawn = []
    for group in groups(folder, document):
        drawn.append(draw(group))
        if on_group:
            on_group()
    out = folder / INDEX
    html = (
        page_environment()
        .get_template("index.html")
        .render(
            kind="experiment",
            name=str(document.get("spec", folder.name)),
            description=spec.get("description", ""),
            file=own,
            seed=document.get("seed"),
            overrides=[] if overrides in ("", "[]") else json.loads(overrides),
            sources=sources,
            outcomes=outcome_counts(document["runs"]),
            monte_carlo=mc,
            statistics=_statistics_page(folder, document),
            columns=columns,
            has_checks=any(c["label"] == CHECKS for c in columns),
            rows=rows,
            total=len(document["runs"]),
            groups=drawn,
            back_link=back_link(out, coming),
        )
    )
    write_whole(out, html)
    return out


def _statistics_page(folder: Path, document: dict) -> dict | None:
    name = document.get("statistics")
    if not name:
        return None
    page = Path(str(name)).with_suffix(".html").name
    return {"file": name, "href": page if (folder / page).is_file() else ""}
