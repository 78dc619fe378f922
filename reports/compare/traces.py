"""What each run contributes to one panel of a comparison figure (:mod:`.comparison`).

A :class:`Panel` is one signal (a comparison gives every signal its own panel, so a line's
colour says only which run it is); its ``traces`` function returns what one run
draws there: its line, or for a Monte Carlo statistics file the 5–95 % band of its runs and
their median; an empty list when the run has no such signal (the finite-difference
baseline has no θ̄). Every array is the file's own samples.

A run on a comparison page of many runs holds its traces already taken and thinned
(:func:`stored`, :mod:`.page_runs`) instead of its channels: each trace function is named
by a key, and a run that holds a trace under that key gives it without reading a channel.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from diffobs.core import fit_exponential

from ..read.runfile import RunFile
from ..run_page.metrics import is_monte_carlo

MC_PREFIX = "/mc"  # a Monte Carlo file's statistics of ``/topic`` are on ``/mc/topic``
TAKEN = "taken_traces"  # a RunFile's attribute: key → its traces, taken by page_runs.take


@dataclass(frozen=True)
class Trace:
    """One drawable piece: ``kind`` "line" (the run's own signal), "band" (``y`` to ``hi``,
    drawn light, under a run's median line), "bound" (a fitted bound, dotted, thin),
    "envelope" (max |·| over a Monte Carlo's runs, dashed), "start" or "target" (markers)."""

    x: np.ndarray
    y: np.ndarray
    kind: str = "line"
    hi: np.ndarray | None = None

    def key(self) -> bytes:
        """Equal keys: the same drawing (two runs that share a noise draw or a path)."""
        digest = hashlib.sha1(self.kind.encode())
        for part in (self.x, self.y) if self.hi is None else (self.x, self.y, self.hi):
            digest.update(np.ascontiguousarray(part, dtype=float).tobytes())
        return digest.digest()


@dataclass(frozen=True)
class Panel:
    """One axes of a comparison: its y label, what each run draws, its scale."""

    ylabel: str
    traces: Callable[[RunFile], list[Trace]]
    log: bool = False
    plane: bool = False  # an x–y plot (the path), not a time series
    xlabel: str = "time [s]"
    overlay: bool = True  # False: runs of like amplitude (noise) get a cell each


TraceFunction = Callable[[RunFile], list[Trace]]


def stored(key: tuple, traces: TraceFunction) -> TraceFunction:
    """``traces`` named by ``key``: a run that holds traces under ``key`` (its attribute
    ``TAKEN``, set by :func:`~.page_runs.take`) gives those, any other run computes them."""

    def lookup(run: RunFile) -> list[Trace]:
        held = getattr(run, TAKEN, None)
        if held is not None and key in held:
            return held[key]
        return traces(run)

    lookup.key = key  # type: ignore[attr-defined]
    lookup.compute = traces  # type: ignore[attr-defined]
    return lookup


def signal(topic: str, name: str, magnitude: bool = False) -> Callable[[RunFile], list[Trace]]:
    """A run's ``topic.name`` as a line (|·|, its positive samples, with ``magnitude``); a
    Monte Carlo file's band and median of it (with ``magnitude``, its max |·| instead)."""

    def traces(run: RunFile) -> list[Trace]:
        if is_monte_carlo(run):
            return _statistics(run, MC_PREFIX + topic, name, magnitude)
        if not run.has(topic, name) or topic not in run.counts:
            return []
        data = run.signals(topic)
        t, y = data["t"], data[name]
        if magnitude:
            y = np.abs(y)
            t, y = t[y > 0], y[y > 0]
        return [Trace(t, y)] if len(t) else []

    return stored(("signal", topic, name, magnitude), traces)


def _statistics(run: RunFile, topic: str, name: str, magnitude: bool) -> list[Trace]:
    if not run.has(topic, f"{name}_p50"):
        return []
    data = run.signals(topic)
    t = data["t"]
    if magnitude:
        peak = data[f"{name}_max_abs"]
        return [Trace(t[peak > 0], peak[peak > 0], "envelope")]
    lo, median, hi = (data[f"{name}_{stat}"] for stat in ("p05", "p50", "p95"))
    return [Trace(t, lo, "band", hi), Trace(t, median)]


def positive(topic: str, name: str) -> Callable[[RunFile], list[Trace]]:
    """A signal that is never negative (H_z) on a log axis: its positive samples; a Monte
    Carlo file's band and median where they are positive."""

    def traces(run: RunFile) -> list[Trace]:
        out = []
        for trace in signal(topic, name)(run):
            keep = trace.y > 0
            hi = None if trace.hi is None else np.maximum(trace.hi[keep], trace.y[keep])
            if keep.any():
                out.append(Trace(trace.x[keep], trace.y[keep], trace.kind, hi))
        return out

    return stored(("positive", topic, name), traces)


def velocity_error(name: str) -> Callable[[RunFile], list[Trace]]:
    """|v̄| or |ω̄| of a run with the bound m·e^{−ρt}·‖ē(0)‖ of eq. (13) fitted to its
    ‖(v̄, ω̄)‖, over the fitted window (a Monte Carlo file: its max |·|)."""
    magnitude = signal("/observer/error", name, magnitude=True)

    def traces(run: RunFile) -> list[Trace]:
        out = magnitude(run)
        if is_monte_carlo(run) or not out:
            return out
        data = run.signals("/observer/error")
        t = data["t"]
        norm = np.hypot(data["v_bar"], data["omega_bar"])
        fit = fit_exponential(t, norm)
        if fit is not None:
            ends = t[(t >= fit.t0) & (t <= fit.t1)][[0, -1]]
            out.append(Trace(ends, fit.bound(ends, norm[0]), "bound"))
        return out

    return stored(("velocity_error", name), traces)


NOISE_FIELDS = (("noise_x", "x"), ("noise_y", "y"), ("noise_theta", r"\theta"))


def shared_noise(runs) -> bool:
    """Whether every run with noise adds one n(t) to all its targets."""
    return all(one_noise(run) for run in runs)


def _one_noise(run: RunFile) -> list[Trace]:
    """Empty when ``run`` adds different noises to its targets (a list, to be stored)."""
    if is_monte_carlo(run) or not run.has("/robot/measurement", "noise_x"):
        return [Trace(np.zeros(0), np.zeros(0))]
    data = run.signals("/robot/measurement")
    present = [data[f] for f, _ in NOISE_FIELDS if data[f].any()]
    one = all(np.array_equal(present[0], y) for y in present[1:])
    return [Trace(np.zeros(0), np.zeros(0))] if one else []


ONE_NOISE = stored(("one_noise",), _one_noise)  # non-empty: one n(t) (kept by a taken run)


def one_noise(run: RunFile) -> bool:
    """Whether ``run`` adds one n(t) to all its targets (or no noise)."""
    return bool(ONE_NOISE(run))


def noise(name: str | None) -> Callable[[RunFile], list[Trace]]:
    """A run's noise on ``name`` (None: its one shared n(t)); nothing for a run without."""

    def traces(run: RunFile) -> list[Trace]:
        if is_monte_carlo(run) or not run.has("/robot/measurement", "noise_x"):
            return []
        data = run.signals("/robot/measurement")
        fields = [name] if name else [f for f, _ in NOISE_FIELDS]
        for f in fields:
            if data[f].any():
                return [Trace(data["t"], data[f])]
        return []

    return stored(("noise", name), traces)


def _path(run: RunFile) -> list[Trace]:
    """The true path in the plane, its start, and the target pose when there is one."""
    if is_monte_carlo(run) or not run.has("/robot/state"):
        return []
    state = run.signals("/robot/state")
    x, y = state["x"], state["y"]
    out = [Trace(x, y), Trace(x[:1], y[:1], "start")]
    target = None if run.is_estimate else run.spec.get("controller", {}).get("target")
    if target:
        out.append(Trace(np.array([target["x"]]), np.array([target["y"]]), "target"))
    return out


path = stored(("path",), _path)


def has_noise(runs) -> bool:
    """Whether any run's measurements carry noise (Fig. 1 is drawn only then)."""
    return any(noise(None)(run) for run in runs)
