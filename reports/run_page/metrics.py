"""The metrics table of a report: per error signal, its start and peak, its late RMS (over
the run's second half), its settling times to 2 % and 1e-6 of its start, and the fitted ρ, m
of eq. (13). The late RMS and the settling time are those of ``core/runs/merit.py``.

A settling time is a property of a noise-free run: under noise |·| keeps coming back above
any small bound, so the last time it does is the run's end. A noisy run's (and an estimate's,
over a recording whose noise is its own) is not computed; the trade-off study gives it from
the run's noise-free twin.

A Monte Carlo statistics file has no single-run signals; its table is, per error signal,
the median, 95th percentile and max |·| over the runs at the final tick (``mc_final_stats``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from diffobs.core import (
    SMOOTHED_TOPIC,
    UNITS,
    ExpFit,
    fit_exponential,
    late_rms,
    second_half,
    settling_time,
)

from ..read.runfile import RunFile

SIGNALS = (
    ("/observer/error", "v_bar", r"$\bar v$", "m/s"),
    ("/observer/error", "omega_bar", r"$\bar\omega$", "rad/s"),
    ("/observer/error", "theta_bar", r"$\bar\theta$", "rad"),
    ("/observer/error", "r_v_bar", r"$\bar r_v$", "1"),
    ("/regulation/error", "x_err", r"$\tilde x$", "m"),
    ("/regulation/error", "y_err", r"$\tilde y$", "m"),
    ("/regulation/error", "theta_err", r"$\tilde\theta$", "rad"),
)
# With ``diffobs estimate --smooth`` and a truth, the smoothed estimate's errors, each in the
# table right after the filter's own.
SMOOTHED = {
    "v_bar": (SMOOTHED_TOPIC, "v_bar", "v_bar, smoothed", r"$\bar v$, smoothed", "m/s"),
    "omega_bar": (
        SMOOTHED_TOPIC, "omega_bar", "omega_bar, smoothed", r"$\bar\omega$, smoothed", "rad/s"
    ),
}  # fmt: skip
TIGHT = 1e-6  # the second settling level, 1e-6 of |s(0)|: convergence to near rounding
MIN_SAMPLES = 2  # a late RMS is over at least two samples


@dataclass(frozen=True)
class SignalMetrics:
    name: str
    label: str
    unit: str
    initial: float
    peak: float
    late_rms: float | None  # RMS over the run's second half; None with fewer than 2 samples there
    t_2pct: float | None  # settling time to 2 % of |s(0)| (∞: never, NaN: s(0) = 0); None: noisy
    t_1e6: float | None  # the same to 1e-6 of |s(0)|
    fit: ExpFit | None
    noisy: str | None = None  # why the settling times are not defined ("noisy run"), else None

    @property
    def t_2pct_text(self) -> str:
        return self._settled(self.t_2pct)

    @property
    def t_1e6_text(self) -> str:
        return self._settled(self.t_1e6)

    def _settled(self, value: float | None) -> str:
        return settling_text(value, self.noisy)


@dataclass(frozen=True)
class MCSignalStats:
    """One signal of a Monte Carlo file at its final tick, over the runs."""

    name: str
    unit: str
    p50: float
    p95: float
    max_abs: float


def settling_text(value: float | None, noisy: str | None) -> str:
    """A settling time as a table cell: seconds, or why there is none."""
    if noisy is not None:
        return f"— ({noisy})"
    if value is None:
        return "—"
    if math.isnan(value):
        return "— (starts at 0)"
    if math.isinf(value):
        return "not settled by the end"
    return f"{value:.3f} s"


def noisy_reason(run: RunFile) -> str | None:
    """Why ``run``'s settling times are not defined (its measurements are noisy: a spec noise
    of nonzero amplitude, or an estimate over a recording), None for a noise-free run."""
    if run.is_estimate:
        return "recorded noise"
    noise = run.spec.get("noise", {})
    if noise.get("kind", "none") == "none":
        return None
    amplitude = noise.get("std", noise.get("half_width", 1.0))
    return None if amplitude == 0 else "noisy run"


def late_window_rms(t: np.ndarray, y: np.ndarray) -> float | None:
    """The late RMS of ``y`` over the second half of ``t``; None with fewer than two samples
    there (a run that stopped at once)."""
    if len(t) < MIN_SAMPLES:
        return None
    window = second_half(t)
    if np.count_nonzero((t >= window[0]) & (t <= window[1])) < MIN_SAMPLES:
        return None
    return late_rms(t, y, window)


def signal_metrics(
    t: np.ndarray, y: np.ndarray, name: str, label: str, unit: str, noisy: str | None = None
) -> SignalMetrics:
    """The metrics of one signal; ``noisy`` (the reason) leaves out its settling times."""
    magnitude = np.abs(y)
    settles = noisy is None and len(t) >= MIN_SAMPLES
    return SignalMetrics(
        name=name,
        label=label,
        unit=unit,
        initial=float(y[0]),
        peak=float(magnitude.max()),
        late_rms=late_window_rms(t, y),
        t_2pct=settling_time(t, y) if settles else None,
        t_1e6=settling_time(t, y, TIGHT) if settles else None,
        fit=fit_exponential(t, magnitude),
        noisy=noisy,
    )


def run_metrics(run: RunFile) -> list[SignalMetrics]:
    """Metrics of every error signal the run has, in the paper's order; the smoothed
    estimate's v̄, ω̄ each after the filter's."""
    out, noisy = [], noisy_reason(run)
    for topic, field, label, unit in SIGNALS:
        if run.has(topic, field):
            data = run.signals(topic)
            out.append(signal_metrics(data["t"], data[field], field, label, unit, noisy))
        smoothed = SMOOTHED.get(field)
        if smoothed is not None and run.has(smoothed[0], smoothed[1]):
            data = run.signals(smoothed[0])
            out.append(signal_metrics(data["t"], data[smoothed[1]], *smoothed[2:], noisy))
    return out


def velocity_error_fit(run: RunFile) -> ExpFit | None:
    """ρ and m of eq. (13) for ‖(v̄, ω̄)‖, the paper's exponential claim (None for a Monte
    Carlo file, which has no single run to fit)."""
    if not run.has("/observer/error"):
        return None
    data = run.signals("/observer/error")
    return fit_exponential(data["t"], np.hypot(data["v_bar"], data["omega_bar"]))


MC_TOPICS = ("/mc/observer/error", "/mc/regulation/error")


def is_monte_carlo(run: RunFile) -> bool:
    """Whether ``run`` is a Monte Carlo statistics file (``<name>-mc.mcap``)."""
    return run.has(MC_TOPICS[0])


def mc_final_stats(run: RunFile) -> list[MCSignalStats]:
    """p50, p95 and max |·| at the final tick of every signal of a Monte Carlo file, channel
    by channel: the paper's signals in ``SIGNALS`` order, then the others (z_v, H_z)."""
    order = {field: i for i, (_, field, _, _) in enumerate(SIGNALS)}
    out = []
    for topic in MC_TOPICS:
        if not run.has(topic) or not run.counts[topic]:
            continue
        names = [f.removesuffix("_p50") for f in run.fields[topic] if f.endswith("_p50")]
        data = run.signals(topic)
        for name in sorted(names, key=lambda n: (order.get(n, len(order)), n)):
            out.append(
                MCSignalStats(
                    name=name,
                    unit=UNITS.get(name, "1"),
                    p50=float(data[f"{name}_p50"][-1]),
                    p95=float(data[f"{name}_p95"][-1]),
                    max_abs=float(data[f"{name}_max_abs"][-1]),
                )
            )
    return out
