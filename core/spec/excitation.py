"""The spec of the ``excitation`` controller (docs/design.md §Controllers; the lines
themselves: core/sim/multisine.py), and the count of its lines that ``band_hz`` is checked
by."""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field, field_validator

from .fields import Model
from .fields import num as _num

MAX_LINES = 2000  # u1's and u2's lines together (the spec refuses more)

# k·f0 ≤ hi is judged to this relative tolerance, so that hi = 1.0 with lo = 0.05 keeps k = 20
# whatever 0.05's binary rounding does to the quotient.
_EDGE = 1e-9


def top_harmonic(lo: float, hi: float) -> float:
    """The largest harmonic number K with K·lo ≤ hi (to a relative 1e-9), as a float: it may be
    huge, and the spec checks it against the cap before anything counts to it."""
    quotient = hi / lo * (1.0 + _EDGE)
    return float(math.floor(quotient)) if quotient < 1e15 else quotient


class ExcitationRms(Model):
    u1: float = _num("rms of u1 over a period [m/s²]", ge=0)
    u2: float = _num("rms of u2 over a period [rad/s²]", ge=0)


class ExcitationController(Model):
    """Open loop, no feedback: zero-mean random-phase multisines on u1 and u2 for system
    identification. f0 = lo, the period T = 1/lo; u1 = Σ A1·sin(2π·k·f0·t + φ_k) over the odd
    harmonics k = 1, 3, 5, …, u2 = Σ A2·sin(2π·k·f0·t + φ_k) over k = 2, 6, 10, … (k ≡ 2
    mod 4), each k·f0 ≤ hi; flat amplitudes A_c = rms_c·√(2/n_c) over the n_c lines of a
    channel, so the rms over a period is ``rms`` exactly. The phases are uniform on [0, 2π)
    from the spec's seed (a stream of their own: the noise is unchanged; the same seed gives
    the same phases). u1(t + T/2) = −u1(t) and u2(t + T/4) = −u2(t): in steady state v and ω
    reverse every period and the path closes (docs/design.md §Controllers)."""

    kind: Literal["excitation"]
    rms: ExcitationRms
    band_hz: tuple[float, float] = Field(
        strict=False,  # a YAML list
        description="[lo, hi]: lo is the fundamental f0 (period 1/lo), the lines lie in [lo, hi]; "
        "0 < 2·lo ≤ hi, at most 2000 lines, hi below log.rate_hz/2 and 0.01/dt [Hz]",
    )

    @field_validator("band_hz")
    @classmethod
    def _band(cls, band: tuple[float, float]) -> tuple[float, float]:
        lo, hi = band
        if not 0 < lo < hi:
            raise ValueError(f"needs 0 < lo < hi, got [{lo!r}, {hi!r}]")
        if hi < 2 * lo * (1 - 1e-9):
            raise ValueError(
                f"u2's lines are the harmonics k = 2, 6, 10, … of lo: hi must be ≥ 2·lo for "
                f"one, got [{lo!r}, {hi!r}]"
            )
        top = top_harmonic(lo, hi)
        lines = (top + 1) // 2 + (top + 2) // 4
        if not lines <= MAX_LINES:  # also a quotient that overflowed
            count = f"{lines:.0f}" if math.isfinite(lines) else "too many"
            raise ValueError(
                f"[{lo!r}, {hi!r}] has {count} lines on u1 and u2 together (hi/lo = "
                f"{hi / lo:.4g}), more than {MAX_LINES}: raise lo or lower hi"
            )
        return band
