"""How each run of a comparison is drawn, the same in every figure of the page.

- **Colour**: one per observer when the runs hold several (the colour its declaration gives:
  the paper's observer blue, the EKF vermillion, the kinematic EKF green, the
  finite-difference baseline grey; others the palette's next), the runs of one observer told
  apart by their dashes; one per run when all have the same observer.
- **Order and weight**: the noisiest run (the largest late RMS of v̄, the RMS over its
  second half) is drawn first and thin, the quietest last and full, so no run hides one
  that is quieter than itself.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from diffobs.core import DEFAULT_OBSERVER, observer_colours

from .runfile import RunFile
from .style import RUN_COLOURS

DASHES = ("-", "--", ":", "-.")
THIN, FULL = 0.55, 1.0  # line widths [pt]


@dataclass(frozen=True)
class RunStyle:
    colour: str
    dashes: str
    width: float
    zorder: float


def observer_kind(run: RunFile) -> str:
    return str(run.spec.get("observer", {}).get("kind", DEFAULT_OBSERVER))


def noisiness(run: RunFile) -> float:
    """The late RMS of v̄ (0 when the run has none: drawn as quiet)."""
    metrics = run.summary.get("metrics", {}).get("v_bar", {})
    value = metrics.get("late_rms", metrics.get("rms"))
    return float(value) if value is not None else 0.0


def run_styles(runs: Sequence[RunFile]) -> list[RunStyle]:
    kinds = [observer_kind(run) for run in runs]
    by_observer = len(set(kinds)) > 1
    colours = observer_colours()
    spare = iter(c for c in RUN_COLOURS if c not in colours.values())
    seen: dict[str, int] = {}
    order = sorted(range(len(runs)), key=lambda i: -noisiness(runs[i]))  # noisiest first
    rank = {i: k for k, i in enumerate(order)}
    noisy_half = set(order[: len(runs) // 2])
    styles = []
    for i, kind in enumerate(kinds):
        if by_observer:
            if kind not in colours:
                colours[kind] = next(spare, "#000000")
            colour, n = colours[kind], seen.get(kind, 0)
            seen[kind] = n + 1
            dashes = DASHES[n % len(DASHES)]
        else:
            colour, dashes = RUN_COLOURS[i % len(RUN_COLOURS)], "-"
        width = THIN if i in noisy_half and len(runs) > 1 else FULL
        styles.append(RunStyle(colour, dashes, width, 2.0 + rank[i]))
    return styles
