"""A recorded signal as the estimate uses it: sample times in whole nanoseconds and values,
checked once (at least two samples, finite, time strictly increasing) with its gaps found.

Also the angle handling a recorded heading needs: the yaw of a quaternion, and an angle
made continuous over time. The observer needs a continuous θ_m (ω̂ = ω_I + a1·θ_m, and
θ̄ = θ̂ − θ_m), and which 2π branch it starts on matters too (docs/design.md §Estimate).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputFileError

# A pause in a signal longer than this many of its own median sample intervals is a gap:
# reported on /log and stderr (the observer holds the last sample across it).
GAP_PERIODS = 10


@dataclass(frozen=True)
class Series:
    """``values[i]`` (one row per sample, ``columns``) at ``t_ns[i]`` on the recording's clock."""

    topic: str
    t_ns: np.ndarray  # int64
    values: np.ndarray  # (n, len(columns)) float64
    columns: tuple[str, ...]
    time_source: str  # "header" (the messages' stamps) or "log" (their log time)

    def column(self, name: str) -> np.ndarray:
        return self.values[:, self.columns.index(name)]

    def gaps(self) -> list[str]:
        """Each pause longer than GAP_PERIODS median intervals, as a phrase naming where."""
        steps = np.diff(self.t_ns)
        median = float(np.median(steps))
        found = np.flatnonzero(steps > GAP_PERIODS * median)
        return [
            f"{self.topic} has no sample for {steps[i] / 1e9:.6g} s after message {i} "
            f"(its median interval is {median / 1e9:.3g} s)"
            for i in found
        ]


def checked(path: str, series: Series) -> Series:
    """``series`` if it can drive the observer; otherwise one line naming the topic and
    the message (0-based, in the order the file holds them) that is wrong."""
    t, topic = series.t_ns, series.topic
    if len(t) < 2:
        raise InputFileError(
            path, f"{topic}: {len(t)} usable sample{'s' * (len(t) != 1)}; at least two needed"
        )
    bad = np.flatnonzero(~np.isfinite(series.values).all(axis=1))
    if len(bad):
        raise InputFileError(path, f"{topic}: message {bad[0]} holds a NaN or infinite value")
    steps = np.diff(t)
    wrong = np.flatnonzero(steps <= 0)
    if len(wrong):
        i = int(wrong[0]) + 1
        what = "repeats the stamp of" if steps[i - 1] == 0 else "goes back in time from"
        raise InputFileError(
            path,
            f"{topic}: message {i} (t = {t[i] / 1e9:.9f} s, {series.time_source} time) {what} "
            f"message {i - 1} (t = {t[i - 1] / 1e9:.9f} s); the samples must be in time order, "
            "each later than the one before (try --time log, or --time header)",
        )
    return series


def yaw_of(qx: np.ndarray, qy: np.ndarray, qz: np.ndarray, qw: np.ndarray) -> np.ndarray:
    """The heading (rotation about z) of unit quaternions, in (−π, π]: the yaw of the ZYX
    Euler angles, as tf2's getYaw gives it."""
    return np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def continuous(angle: np.ndarray, near: float | None = None) -> np.ndarray:
    """``angle`` unwrapped over time (no step larger than π), on the 2π branch whose first
    value is nearest ``near`` (the first value's own if None)."""
    out = np.unwrap(angle)
    if near is not None:
        out += 2.0 * math.pi * round((near - out[0]) / (2.0 * math.pi))
    return out
