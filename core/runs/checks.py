"""Judge a spec's checks (docs/design.md §Checks) on a run while its blocks of rows stream by.

A check's window is ``after ≤ t ≤ before`` (``before`` None: the run's end); ``bounded`` looks
at the whole run and ``final_below`` at its last row. Each check keeps a few numbers (the peak
|s| of its window, the last |s|), so memory does not grow with the run, except
``rate_at_least``, which keeps its window's samples for :func:`fit_exponential` (eq. 13).

A claim is only proven on rows that cover it: a window with no samples, or one the run stopped
short of, fails; so does every check of a run that did not finish, unless its window ended
before the run stopped.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from ..signals import CHANNELS, COL
from ..spec.checks import Check
from .fit import fit_exponential

T = COL["t"]
WINDOWED = (
    "max_abs", "max_abs_at_least", "rate_at_least",
    "rms_below", "rms_at_least", "mean_below", "mean_at_least",
)  # fmt: skip
AT_LEAST = ("max_abs_at_least", "rms_at_least", "mean_at_least")
MIN_FIT_SAMPLES = 10  # fit_exponential's least number of positive samples


@dataclass(frozen=True)
class CheckResult:
    name: str  # check.label
    signal: str  # e.g. observer_error.v_bar
    kind: str
    threshold: float
    value: float | None  # max |s| of the window, the fitted rate, |s(T)|; None: not measured
    passed: bool
    detail: str  # one short line saying what was measured and why it passed or failed

    def as_dict(self) -> dict:
        """JSON-safe: a non-finite value becomes None."""
        out = asdict(self)
        for key in ("value", "threshold"):
            if out[key] is not None and not math.isfinite(out[key]):
                out[key] = None
        return out


def column_of(check: Check) -> int:
    """The rows column of ``check.signal``: ``robot_measurement.x`` is column ``x_m``."""
    return COL[dict(CHANNELS[check.topic])[check.field]]


class CheckEvaluator:
    """Feed a run's blocks with :meth:`add`, then :meth:`results` judges every check.

    Only the checks whose ``variants`` is None or contains ``variant`` are kept.
    """

    def __init__(self, checks: Sequence[Check], variant: str = "base") -> None:
        self.checks = tuple(c for c in checks if c.variants is None or variant in c.variants)
        self._trackers = [_Tracker(c) for c in self.checks]
        self._t_first: float | None = None
        self._t_end: float | None = None

    def add(self, rows: np.ndarray) -> None:
        """One block of rows, later than the previous one; the rows may be reused afterwards."""
        if not len(rows):
            return
        t = rows[:, T]
        if self._t_end is not None and not t[0] > self._t_end:
            raise ValueError(
                f"blocks must arrive in time order: this one starts at t = {t[0]:g} s, "
                f"the previous ended at {self._t_end:g} s"
            )
        if self._t_first is None:
            self._t_first = float(t[0])
        self._t_end = float(t[-1])
        for tracker in self._trackers:
            tracker.add(t, rows)

    def results(self, complete: bool = True) -> list[CheckResult]:
        """One result per kept check, in spec order; ``complete=False`` for a run that stopped
        early (interrupted or diverged), which proves only the windows it got past."""
        return [tr.result(self._t_first, self._t_end, complete) for tr in self._trackers]


class _Tracker:
    """What one check needs of the rows seen so far."""

    def __init__(self, check: Check) -> None:
        self.check = check
        self.col = column_of(check)
        windowed = check.kind in WINDOWED
        self.lo = check.after if windowed else -math.inf
        self.hi = check.before if windowed and check.before is not None else math.inf
        self.count = 0  # samples seen in the window
        self.peak = -math.inf
        self.last = math.nan  # |s| of the window's latest sample
        self.t_bad: float | None = None  # first time |s| was not finite
        self.samples: list[tuple[np.ndarray, np.ndarray]] = []  # rate_at_least only
        self.total = 0.0  # Σ s over the window (mean_*)
        self.total_sq = 0.0  # Σ s² over the window (rms_*)

    def add(self, t: np.ndarray, rows: np.ndarray) -> None:
        if self.check.kind == "final_below":
            i0, i1 = len(t) - 1, len(t)
        else:
            i0 = int(np.searchsorted(t, self.lo, side="left"))
            i1 = int(np.searchsorted(t, self.hi, side="right"))
        if i0 >= i1:
            return
        values = rows[i0:i1, self.col]
        magnitude = np.abs(values)
        self.count += len(magnitude)
        self.last = float(magnitude[-1])
        finite = np.isfinite(magnitude)
        if not finite.all():
            if self.t_bad is None:
                self.t_bad = float(t[i0:i1][~finite][0])
            return
        self.peak = max(self.peak, float(magnitude.max()))
        self.total += float(values.sum())
        self.total_sq += float(np.dot(values, values))
        if self.check.kind == "rate_at_least":
            self.samples.append((t[i0:i1].copy(), magnitude))

    def result(self, t_first: float | None, t_end: float | None, complete: bool) -> CheckResult:
        c = self.check
        signal = c.signal
        if t_first is None or t_end is None:
            return self._judge(None, False, "no samples: the run logged no rows", complete)
        if self.count == 0:
            if t_end < self.lo:
                why = f"no samples after {self.lo:g} s: the run ended at {t_end:g} s"
            else:
                why = f"no samples in [{self.lo:g}, {self.hi:g}] s (rows {t_first:g}–{t_end:g} s)"
            return self._judge(None, False, why, complete)
        if self.t_bad is not None:
            return self._judge(
                None, False, f"{signal} is not finite at t = {self.t_bad:g} s", complete
            )

        # Does the run cover the claim? A window with an end is covered once the run got there;
        # one that runs to the end of the run (and bounded, final_below) only by a finished run.
        covered = complete if math.isinf(self.hi) else t_end >= self.hi
        end = f"{self.hi:g}" if math.isfinite(self.hi) and covered else f"{t_end:g}"
        window = f"[{self.lo:g}, {end}] s"
        threshold = c.threshold
        if c.kind == "rate_at_least":
            value, passed, text = self._rate(window, threshold)
        elif c.kind == "final_below":
            value = self.last
            passed = value <= threshold
            text = f"|{signal}| at the last row, t = {t_end:g} s, = {value:.4g}"
            text += f" {'≤' if passed else '>'} {threshold:g}"
        else:
            if c.kind.startswith("rms"):
                value, what = math.sqrt(self.total_sq / self.count), f"RMS of {signal}"
            elif c.kind.startswith("mean"):
                value, what = self.total / self.count, f"mean of {signal}"
            else:
                value, what = self.peak, f"max |{signal}|"
            if c.kind in AT_LEAST:
                passed = value >= threshold
                relation = "≥" if passed else "<"
            else:
                passed = value <= threshold
                relation = "≤" if passed else ">"
            where = f"the run [{t_first:g}, {t_end:g}] s" if c.kind == "bounded" else window
            text = f"{what} over {where} = {value:.4g} {relation} {threshold:g}"
        if not covered:
            passed = False
            if math.isinf(self.hi):
                text += f"; the run stopped at {t_end:g} s, before its end"
            else:
                text += f"; the run ended at {t_end:g} s, before the window's end {self.hi:g} s"
        return self._judge(value, passed, text, complete)

    def _rate(self, window: str, threshold: float) -> tuple[float | None, bool, str]:
        c = self.check
        t = np.concatenate([s[0] for s in self.samples])
        magnitude = np.concatenate([s[1] for s in self.samples])
        fit = fit_exponential(t, magnitude, t0=c.after, t1=c.before)
        if fit is None:
            if magnitude[0] <= 0:
                why = f"|s| = 0 at the window's start t = {t[0]:g} s"
            else:
                why = f"fewer than {MIN_FIT_SAMPLES} positive samples to fit"
            return None, False, f"no exponential fit of |{c.signal}| over {window}: {why}"
        passed = fit.rho >= threshold
        text = (
            f"decay rate of |{c.signal}| fitted over [{fit.t0:g}, {fit.t1:g}] s = "
            f"{fit.rho:.4g} 1/s {'≥' if passed else '<'} {threshold:g}"
        )
        return fit.rho, passed, text

    def _judge(self, value: float | None, passed: bool, text: str, complete: bool) -> CheckResult:
        c = self.check
        if value is not None and not math.isfinite(value):
            value, passed = None, False
        if c.bound_from is not None:
            text += f" (the bound {c.bound_from})"
        if not complete:
            text += " (run incomplete)"
        return CheckResult(
            name=c.label,
            signal=c.signal,
            kind=c.kind,
            threshold=c.threshold,
            value=value,
            passed=passed,
            detail=text,
        )
