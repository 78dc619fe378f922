"""What a run is judged by without a truth, as the page shows it: read from its summary's
``diagnostics`` (``core/runs/innovations.py``, ``core/runs/prediction.py``).

- **NIS** (a Kalman filter): per measurement kind, the mean NIS over its corrections against
  the two-sided 95 % band of the mean of as many χ² samples of its degrees of freedom.
- **Whiteness** (a Kalman filter): per kind, the share of the autocorrelation's lags 1–50 of
  its normalised innovations outside ±1.96/√N; ``white`` when at most 10 % are.
- **Pose prediction** (every estimator): the RMS of the measured pose minus the pose
  predicted k·Δ ahead from the estimate, per horizon; √(x² + y²) at the ranking horizon
  (``position_rms``) is the figure that ranks estimators (:mod:`..compare.ranking`).

A malformed ``diagnostics`` entry (a file not written by diffobs) is left out, not shown.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from diffobs.core import position_rms

from ..compare.run_styles import observer_text
from ..read.runfile import RunFile
from .estimators import Consistency
from .metrics import is_monte_carlo

KIND_NAMES = {"pose": "pose", "wheel_speeds": "wheel speeds", "gyro": "gyro", "twist": "twist"}
WHITE = (
    "Innovations white: what the filter could not predict is noise, as a consistent filter's is."
)
NOT_WHITE = (
    "Innovations not white: the filter's model misses something it should track — its q "
    "is too small for its model error, or R is wrong."
)
NIS_HIGH = (
    "NIS mean above its band: the innovations are larger than the filter expects — "
    "it is overconfident (R or q too small)."
)
NIS_LOW = (
    "NIS mean below its band: the innovations are smaller than the filter expects — "
    "it is too cautious (R or q too large)."
)
NO_FILTER = "No innovations to test: {observer} is no Kalman filter."
NEEDS_TRUTH = "v̄, ω̄ and their RMS (late RMS, a filter's NEES) need one"


@dataclass(frozen=True)
class NisRow:
    """One measurement kind's mean NIS against its band."""

    kind: str  # "pose", "wheel speeds", …
    consistency: Consistency  # its dof the summary's: the pose's is the rank of R

    @property
    def line(self) -> str | None:
        """What a mean outside its band says, in one line; None inside it."""
        if self.consistency.inside:
            return None
        high = self.consistency.mean > self.consistency.band[1]
        return f"{self.kind}: {NIS_HIGH if high else NIS_LOW}"


@dataclass(frozen=True)
class WhitenessRow:
    """One measurement kind's whiteness test."""

    kind: str
    lags: int
    bound: float  # 1.96/√N
    share_outside: float  # of the lags of every component
    white: bool

    @property
    def share_text(self) -> str:
        return f"{100 * self.share_outside:.0f} %"

    @property
    def verdict(self) -> str:
        """E.g. ``✗ not white (43 % of lags outside)``: in words, not colour alone."""
        mark = "✓ white" if self.white else "✗ not white"
        return f"{mark} ({self.share_text} of lags outside)"

    @property
    def title(self) -> str:
        """The whiteness figure's title of this kind."""
        word = "white" if self.white else "not white"
        return f"{self.kind}: {self.share_text} of lags outside ±{self.bound:.2g}, {word}"


@dataclass(frozen=True)
class Horizon:
    """The pose prediction RMS at one horizon k·Δ; x, y, θ None without a start."""

    k: int
    seconds: float
    starts: int
    x: float | None
    y: float | None
    theta: float | None
    position: float | None  # √(x² + y²) [m]
    ranks: bool  # the ranking horizon


@dataclass(frozen=True)
class Prediction:
    interval: float  # Δ [s], the pose interval
    model: str  # "the spec's model" or "kinematic"
    ranked_by: int  # k of the ranking horizon
    horizons: list[Horizon]
    error: float | None  # position_rms at the ranking horizon [m]

    @property
    def ranking(self) -> Horizon | None:
        return next((h for h in self.horizons if h.ranks), None)

    @property
    def horizon_text(self) -> str:
        """E.g. ``100·Δ = 0.1 s``."""
        h = self.ranking
        return f"{self.ranked_by}·Δ" + (f" = {h.seconds:.4g} s" if h else "")


@dataclass(frozen=True)
class Diagnostics:
    """A run's diagnostics: its filter's tests (empty lists for another estimator) and its
    pose prediction."""

    label: str
    observer: str
    is_filter: bool
    corrections: int | None
    seen: int | None
    log_likelihood: float | None
    nis: list[NisRow]
    whiteness: list[WhitenessRow]
    prediction: Prediction | None

    @property
    def lines(self) -> list[str]:
        """The plain lines that say what the tests found."""
        out = [row.line for row in self.nis if row.line]
        failed = [w.kind for w in self.whiteness if not w.white]
        if self.whiteness and not failed:
            out.append(WHITE)
        elif failed and len(failed) < len(self.whiteness):
            white = [w.kind for w in self.whiteness if w.white]
            out.append(f"{NOT_WHITE} (Those of the {', '.join(failed)}; the "
                       f"{', '.join(white)} innovations are white.)")  # fmt: skip
        elif failed:
            out.append(NOT_WHITE)
        if not self.is_filter:
            out.append(NO_FILTER.format(observer=self.observer))
        return out

    def nis_of(self, kind: str) -> NisRow | None:
        return next((row for row in self.nis if row.kind == KIND_NAMES.get(kind, kind)), None)

    def whiteness_of(self, kind: str) -> WhitenessRow | None:
        wanted = KIND_NAMES.get(kind, kind)
        return next((row for row in self.whiteness if row.kind == wanted), None)


NO_DIAGNOSTICS = Diagnostics("", "", False, None, None, None, [], [], None)


def diagnostics_of(run: RunFile, label: str) -> Diagnostics | None:
    """``run``'s diagnostics, or None for a run without (a Monte Carlo statistics file, a
    file written before diffobs judged runs without a truth)."""
    given = run.summary.get("diagnostics")
    if is_monte_carlo(run) or not isinstance(given, dict) or not given:
        return None
    try:
        nis = [_nis_row(kind, n) for kind, n in (given.get("nis_mean") or {}).items()]
        whiteness = [
            whiteness_row(kind, w) for kind, w in (given.get("innovation_whiteness") or {}).items()
        ]
        prediction = _prediction(given.get("prediction_rms"))
    except (KeyError, TypeError, ValueError, AttributeError):
        return None
    return Diagnostics(
        label=label,
        observer=observer_text(run),
        is_filter="nis_mean" in given,
        corrections=given.get("corrections"),
        seen=given.get("seen"),
        log_likelihood=given.get("log_likelihood"),
        nis=nis,
        whiteness=whiteness,
        prediction=prediction,
    )


def _nis_row(kind: str, n: dict) -> NisRow:
    low, high = (float(b) for b in n["band"])
    return NisRow(
        KIND_NAMES.get(kind, kind),
        Consistency(float(n["value"]), int(n["dof"]), int(n["corrections"]), (low, high)),
    )


def whiteness_row(kind: str, w: dict) -> WhitenessRow:
    return WhitenessRow(
        KIND_NAMES.get(kind, kind),
        int(w["lags"]),
        float(w["bound"]),
        float(w["share_outside"]),
        bool(w["white"]),
    )


def _prediction(given: dict | None) -> Prediction | None:
    if not given:
        return None
    ranked_by = int(given["ranked_by"])
    horizons = [
        Horizon(
            k=int(h["k"]),
            seconds=float(h["seconds"]),
            starts=int(h["starts"]),
            x=h["x"],
            y=h["y"],
            theta=h["theta"],
            position=position_rms(given, int(h["k"])),
            ranks=int(h["k"]) == ranked_by,
        )
        for h in given["horizons"]
    ]
    return Prediction(
        interval=float(given["interval"]),
        model=str(given["model"]),
        ranked_by=ranked_by,
        horizons=horizons,
        error=position_rms(given),
    )


def whiteness_of(run: RunFile) -> dict[str, dict]:
    """The ``innovation_whiteness`` entries of ``run``'s summary with their autocorrelation
    (kind → entry), those that hold one; empty for a run without."""
    given = run.summary.get("diagnostics")
    if not isinstance(given, dict) or is_monte_carlo(run):
        return {}
    entries = given.get("innovation_whiteness") or {}
    if not isinstance(entries, dict):
        return {}
    out = {}
    for kind, w in entries.items():
        try:
            whiteness_row(kind, w)
        except (KeyError, TypeError, ValueError):
            continue
        if isinstance(w.get("autocorrelation"), dict):
            out[kind] = w
    return out


def has_truth(run: RunFile) -> bool:
    """Whether ``run`` can be judged against a truth: a simulation, or an estimate with one
    (its ``/robot/state``, or the errors against it)."""
    if not run.is_estimate:
        return True
    return run.has("/robot/state") or run.has("/observer/error")


def truth_note(runs: Sequence[RunFile], labels: Sequence[str]) -> str | None:
    """The line near the top of a page with estimates without a truth: what needs one and
    what is judged instead; None when every run has a truth."""
    blind = [label for run, label in zip(runs, labels, strict=True) if not has_truth(run)]
    if not blind:
        return None
    filters = any((diagnostics_of(run, "") or NO_DIAGNOSTICS).is_filter for run in runs)
    judged = "the innovations and the pose prediction" if filters else "the pose prediction"
    if len(runs) == 1:
        return f"No truth in this recording: {NEEDS_TRUTH}; what is judged here is {judged}."
    if len(blind) == len(runs):
        return (
            f"No truth in these recordings: {NEEDS_TRUTH}; what is judged here is {judged}, "
            "and the runs are ranked by their pose prediction error."
        )
    return (
        f"No truth in the recording of {', '.join(blind)}: {NEEDS_TRUTH}, so "
        f"{'it is' if len(blind) == 1 else 'they are'} in the ranking by pose prediction "
        "error but not in the tables of errors."
    )
