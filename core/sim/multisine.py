"""The ``excitation`` controller's inputs: zero-mean random-phase multisines on u1 and u2
(docs/design.md §Controllers).

With the fundamental f0 = lo (``band_hz = [lo, hi]``) and the period T = 1/f0,

    u1(t) = Σ_k A1·sin(2π·k·f0·t + φ_k),   k = 1, 3, 5, …       (odd), k·f0 ≤ hi
    u2(t) = Σ_k A2·sin(2π·k·f0·t + φ_k),   k = 2, 6, 10, …      (k ≡ 2 mod 4), k·f0 ≤ hi
    A_c = rms_c·√(2/n_c)                                        (n_c lines on channel c)

so that the rms of u_c over a period is rms_c exactly. Odd harmonics give the half-wave
symmetry u1(t + T/2) = −u1(t); the harmonics k ≡ 2 mod 4 give u2(t + T/4) = −u2(t).

The phases are uniform on [0, 2π), u1's lines first, from a numpy Generator seeded by
``SeedSequence(seed).spawn(2)[1]``: independent of the noise's stream (its first child,
core/sim/noise.py), which therefore draws what it drew before this controller existed. The
same seed gives the same phases.

This module is plain numpy (the kernel evaluates the lines, core/sim/controller.py); the
spec counts the lines to validate ``band_hz`` (core/spec/excitation.py: ``top_harmonic``).
"""

from __future__ import annotations

import math

import numpy as np

from ..spec.excitation import top_harmonic


def harmonics(lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """The harmonic numbers k of u1's lines (odd) and of u2's (k ≡ 2 mod 4), k·lo ≤ hi."""
    top = int(top_harmonic(lo, hi))
    return np.arange(1, top + 1, 2), np.arange(2, top + 1, 4)


def phase_generator(seed: int) -> np.random.Generator:
    """The phases' Generator: ``SeedSequence(seed)``'s second child (the noise has the first)."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed).spawn(2)[1]))


def lines(lo: float, hi: float, rms_u1: float, rms_u2: float, seed: int) -> np.ndarray:
    """The lines of u1 then u2 as one C-contiguous float64 array of rows
    [2π·k·f0, amplitude, phase]; u1 has the first ``len(harmonics(lo, hi)[0])`` rows."""
    k1, k2 = harmonics(lo, hi)
    phases = phase_generator(seed).uniform(0.0, 2.0 * math.pi, len(k1) + len(k2))
    out = np.empty((len(k1) + len(k2), 3))
    out[:, 0] = 2.0 * math.pi * lo * np.concatenate((k1, k2))
    out[: len(k1), 1] = rms_u1 * math.sqrt(2.0 / len(k1)) if len(k1) else 0.0
    out[len(k1) :, 1] = rms_u2 * math.sqrt(2.0 / len(k2)) if len(k2) else 0.0
    out[:, 2] = phases
    return out


NO_LINES = np.zeros((0, 3))  # the other controllers' (one array type for every kernel)
