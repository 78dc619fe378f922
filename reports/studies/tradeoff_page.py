"""The page of a trade-off study (``diffobs report DIR/tradeoff.json...``): for each study
(the exact model, a friction belief off, …) late RMS against settling time, one line per
estimator through its settings, its Pareto frontier solid, the marked settings (the paper's
gains, the shipped defaults) drawn as their own markers; the table of every setting and the
study's checks. docs/design.md §Trade-off study."""

from __future__ import annotations

import json
import math
from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path

import matplotlib
from diffobs.core import InputFileError, observer_colours, observer_labels, write_whole

from ..index.index_links import back_link
from ..run_page.html import inline_svg, page_environment
from ..style import COLUMN_WIDTH, PAPER_RC

SIGNALS = (("v", r"$\bar v$", "m/s"), ("omega", r"$\bar\omega$", "rad/s"))
MARKERS = ("*", "s", "D", "^")  # one per mark label, in order of first appearance


@dataclass(frozen=True)
class Study:
    path: Path
    name: str
    data: dict

    @property
    def rows(self) -> list[dict]:
        return self.data["rows"]


def is_tradeoff(path: Path) -> bool:
    """A study's ``tradeoff.json`` or ``tradeoff.csv``, or a folder holding one."""
    path = Path(path)
    return path.name in ("tradeoff.json", "tradeoff.csv") or (path / "tradeoff.json").is_file()


def open_study(path: Path) -> Study:
    """The study at ``path`` (its JSON, the CSV beside it, or its folder)."""
    path = Path(path)
    json_path = path / "tradeoff.json" if path.is_dir() else path.with_name("tradeoff.json")
    try:
        data = json.loads(json_path.read_text("utf-8"))
    except FileNotFoundError:
        raise InputFileError(
            str(json_path), "no such file: diffobs run a trade-off study first"
        ) from None
    except (OSError, ValueError) as exc:
        raise InputFileError(str(json_path), f"not a trade-off study's JSON ({exc})") from None
    if not isinstance(data, dict) or data.get("kind") != "tradeoff":
        raise InputFileError(str(json_path), "not a trade-off study's JSON (no kind: tradeoff)")
    for row in data["rows"]:  # JSON has no ∞: a t_s of null never settled
        for key in ("t_s_v", "t_s_omega"):
            row[key] = math.inf if row[key] is None else row[key]
    return Study(json_path, str(data.get("name") or json_path.parent.name), data)


def _svg(fig, figures_dir: Path | None, stem: str, fmt: str) -> str:
    """The page's SVG of ``fig``, saved alone to ``figures_dir`` first when one is given."""
    if figures_dir is not None:
        figures_dir.mkdir(parents=True, exist_ok=True)
        fig.savefig(figures_dir / f"{stem}.{fmt}", format=fmt, dpi=200, metadata=None)
    return inline_svg(fig)


def frontier_figure(study: Study):
    """Late RMS (log) against t_s (log) for v̄ and ω̄, one line an estimator."""
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    colours = observer_colours()
    labels = list(dict.fromkeys(m for r in study.rows for m in r["marks"]))
    marker = {label: MARKERS[i % len(MARKERS)] for i, label in enumerate(labels)}
    fig, axes = plt.subplots(1, 2, figsize=(2 * COLUMN_WIDTH, 2.6))
    kinds = list(dict.fromkeys(r["estimator"] for r in study.rows))
    for ax, (key, symbol, unit) in zip(axes, SIGNALS, strict=True):
        for kind in kinds:
            colour = colours.get(kind, "#000000")
            index = [i for i, r in enumerate(study.rows) if r["estimator"] == kind]
            settled = sorted(
                (i for i in index if math.isfinite(study.rows[i][f"t_s_{key}"])),
                key=lambda i: study.rows[i][f"t_s_{key}"],
            )
            xs = [study.rows[i][f"t_s_{key}"] for i in settled]
            ys = [study.rows[i][f"late_rms_{key}"] for i in settled]
            se = [study.rows[i][f"late_rms_{key}_se"] for i in settled]
            ax.errorbar(xs, ys, yerr=se, fmt="o", ms=2.8, color=colour, lw=0.6, zorder=3)
            ax.plot(xs, ys, ls=":", lw=0.7, color=colour, zorder=2)
            front = study.data["frontier"][kind][key]
            ax.plot(
                [study.rows[i][f"t_s_{key}"] for i in front],
                [study.rows[i][f"late_rms_{key}"] for i in front],
                ls="-", lw=1.4, color=colour, zorder=2,
            )  # fmt: skip
            for i in index:
                row = study.rows[i]
                for label in row["marks"]:
                    if math.isfinite(row[f"t_s_{key}"]):
                        ax.plot(row[f"t_s_{key}"], row[f"late_rms_{key}"], marker[label],
                                ms=8, mfc="none", mec=colour, mew=1.0, zorder=4)  # fmt: skip
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"settling time $t_s$ of |{symbol}| (noise-free twin) [s]")
        ax.set_ylabel(f"late RMS of {symbol} [{unit}]")
    handles = [Line2D([], [], color=colours.get(k, "#000000"), marker="o", ms=3,
                      label=observer_labels().get(k, k)) for k in kinds]  # fmt: skip
    handles.append(Line2D([], [], color="#555555", lw=1.4, label="Pareto frontier"))
    handles.append(Line2D([], [], color="#555555", lw=0.7, ls=":", label="other settings"))
    handles += [Line2D([], [], color="#555555", marker=marker[m], ms=7, mfc="none", ls="",
                       label=m) for m in labels]  # fmt: skip
    fig.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, -0.02), ncol=4)
    fig.tight_layout(rect=(0, 0.2, 1, 1))
    return fig


def caption(study: Study) -> str:
    d = study.data
    never = [r for r in study.rows if not math.isfinite(r["t_s_v"])]
    text = (
        f"{study.name}: late RMS over [{d['late'][0]:g}, {d['late'][1]:g}] s of the noisy runs "
        f"(mean of {d['seeds']} seeds, bars ±1 standard error) against the settling time to "
        "2 % of the start in the noise-free twin; every estimator starts from "
        f"v̄(0) = {d['start']['v']:g} m/s, ω̄(0) = {d['start']['omega']:g} rad/s. Solid: "
        "each estimator's Pareto frontier; dotted: its other settings, in order of t_s."
    )
    if never:
        text += f" Not drawn: {len(never)} settings whose |v̄| never settles within the run."
    return text


def render_tradeoff(
    studies: list[Study],
    out: Path,
    figures_dir: Path | None = None,
    fmt: str = "pdf",
    coming: Collection[Path] = (),
) -> Path:
    """Write the page of ``studies`` to ``out`` whole; each figure also to ``figures_dir``;
    it links back to an index (:func:`..index.index_links.back_link`, ``coming`` as there)."""
    figures = []
    with matplotlib.rc_context({**PAPER_RC, "svg.hashsalt": "diffobs-tradeoff"}):
        for study in studies:
            fig = frontier_figure(study)
            figures.append((caption(study), _svg(fig, figures_dir, f"{study.name}", fmt)))
    html = (
        page_environment()
        .get_template("tradeoff.html")
        .render(
            title=", ".join(s.name for s in studies),
            studies=studies,
            figures=figures,
            names=observer_labels(),
            inf=math.inf,
            back_link=back_link(out, coming),
        )
    )
    write_whole(out, html)
    return out
