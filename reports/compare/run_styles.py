"""How each run of a comparison is drawn, the same in every figure of the page.

- **Colour**: one per run. When every run has an observer of its own, the colour its
  declaration gives (the paper's observer blue, the EKF vermillion, the kinematic EKF green,
  the finite-difference baseline grey; others the palette's next); otherwise Okabe-Ito up to
  seven runs, twenty colours past that.
- **Order and weight**: the noisiest run (the largest late RMS of v̄, the RMS over its
  second half) is drawn first and thin, the quietest last and full, so no run hides one
  that is quieter than itself; a Monte Carlo file's translucent band and median go over
  the single runs, which show through it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from diffobs.core import DEFAULT_OBSERVER, observer_colours

from ..read.runfile import RunFile
from ..run_page.metrics import is_monte_carlo
from ..style import MANY_COLOURS, RUN_COLOURS

THIN, FULL = 0.55, 1.0  # line widths [pt]


@dataclass(frozen=True)
class RunStyle:
    colour: str
    width: float  # [pt]
    zorder: float  # drawing order: the noisiest first


def observer_kind(run: RunFile) -> str:
    return str(run.spec.get("observer", {}).get("kind", DEFAULT_OBSERVER))


def observer_text(run: RunFile) -> str:
    """The observer's kind and, for a filter fed more than the pose (or not the pose), what
    it corrects with: ``kinematic-ekf (pose, wheel speeds, gyro)``."""
    kind = observer_kind(run)
    given = run.spec.get("observer", {}).get("measurements")
    if not isinstance(given, dict):
        return kind
    used = [k.replace("_", " ") for k in ("pose", "wheel_speeds", "gyro", "twist") if given.get(k)]
    return kind if used == ["pose"] else f"{kind} ({', '.join(used)})"


def uses_pose(run: RunFile) -> bool:
    """Whether the run's observer corrects with the pose (its NIS is the pose's)."""
    given = run.spec.get("observer", {}).get("measurements")
    return not isinstance(given, dict) or bool(given.get("pose", True))


def noisiness(run: RunFile) -> float:
    """The late RMS of v̄ (a Monte Carlo file: its runs' mean of it; 0 when the run has
    none: drawn as quiet)."""
    metrics = run.summary.get("metrics", {}).get("v_bar", {})
    value = metrics.get("late_rms", metrics.get("rms"))
    if value is None:
        value = run.summary.get("spread", {}).get("v_bar", {}).get("late_rms", {}).get("mean")
    return float(value) if value is not None else 0.0


def run_styles(runs: Sequence[RunFile]) -> list[RunStyle]:
    kinds = [observer_kind(run) for run in runs]
    by_observer = 1 < len(runs) == len(set(kinds))
    palette = RUN_COLOURS if len(runs) <= len(RUN_COLOURS) else MANY_COLOURS
    colours = observer_colours()
    spare = iter(c for c in RUN_COLOURS if c not in colours.values())
    order = sorted(  # bands over lines, then the noisiest first
        range(len(runs)), key=lambda i: (is_monte_carlo(runs[i]), -noisiness(runs[i]))
    )
    rank = {i: k for k, i in enumerate(order)}
    noisy_half = set(order[: len(runs) // 2])
    styles = []
    for i, kind in enumerate(kinds):
        if by_observer:
            if kind not in colours:
                colours[kind] = next(spare, "#000000")
            colour = colours[kind]
        else:
            colour = palette[i % len(palette)]
        width = THIN if i in noisy_half and len(runs) > 1 else FULL
        styles.append(RunStyle(colour, width, 2.0 + rank[i]))
    return styles
