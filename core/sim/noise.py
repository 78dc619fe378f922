"""Measurement noise n(t): drawn at ``noise.rate_hz`` from a seeded numpy Generator, held.

Draw j covers the steps ``j·steps_per_draw … (j+1)·steps_per_draw − 1``. Draws come in
blocks as the run advances, and a block's rows go once released, so memory stays bounded; a
block's rows are exactly those a single up-front draw would give (numpy's Generator streams
are sequential), whatever the block sizes. The generator is seeded from
``SeedSequence(seed)``'s first child, so the noise realisation depends on the seed alone:
variants of one spec see the same n(t).
"""

from __future__ import annotations

import numpy as np

from ..spec.model import Noise

TARGET_COLUMNS = {"x": 0, "y": 1, "theta": 2}


def noise_generator(seed: int) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed).spawn(1)[0]))


class NoiseSource:
    """Rows ``(n_x, n_y, n_θ)`` of held noise, served in increasing, contiguous windows."""

    def __init__(self, noise: Noise, seed: int) -> None:
        self._noise = noise
        self._rng = noise_generator(seed)
        self._mask = np.zeros(3)
        if noise.kind != "none":
            self._mask[[TARGET_COLUMNS[t] for t in noise.targets]] = 1.0
        self._start = 0  # draw index of self._rows[0]
        self._rows = np.zeros((0, 3))

    def window(self, j_lo: int, j_hi: int) -> np.ndarray:
        """Draws ``j_lo … j_hi`` (inclusive); ``j_lo`` never goes back before an earlier one."""
        if self._noise.kind == "none":
            return np.zeros((j_hi - j_lo + 1, 3))
        keep = self._rows[j_lo - self._start :]
        missing = j_hi + 1 - (self._start + len(self._rows))
        if missing > 0:
            rows = np.empty((len(keep) + missing, 3))
            rows[: len(keep)] = keep
            self._draw(rows[len(keep) :])
            keep = rows
        self._start, self._rows = j_lo, keep
        return keep[: j_hi - j_lo + 1]

    def release(self, j: int) -> None:
        """Draws before ``j`` will not be asked for again: the rows held for them go (a Monte
        Carlo's runs each hold only the draw a block shares with the next, not a block's)."""
        j = min(j, self._start + len(self._rows))  # the generator is past the rows held
        if j > self._start:
            self._rows = self._rows[j - self._start :].copy()
            self._start = j

    def _draw(self, out: np.ndarray) -> None:
        """The next ``len(out)`` draws into ``out``: numpy's ``standard_normal((n, width))·std``
        or ``uniform(−h, h, (n, width))``, times the mask; width 1 if ``shared`` (one value
        serves every target), else 3 (one per column, whatever ``targets`` says)."""
        noise = self._noise
        shape = (len(out), 1 if noise.shared else 3)  # type: ignore[union-attr]  # not NoNoise
        if noise.kind == "gaussian":
            draws = self._rng.standard_normal(shape) * noise.std
        else:
            draws = self._rng.uniform(-noise.half_width, noise.half_width, shape)  # type: ignore[union-attr]  # not NoNoise
        np.multiply(draws, self._mask, out=out)
