"""The metrics table of a report: per error signal, peak, RMS after the transient, settling
times to 2 % and 1e-6 of the start, and the fitted ρ, m of eq. (13).

A Monte Carlo statistics file has no single-run signals; its table is, per error signal,
the median, 95th percentile and max |·| over the runs at the final tick (``mc_final_stats``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from diffobs.core import UNITS, ExpFit, fit_exponential

from .runfile import RunFile

SIGNALS = (
    ("/observer/error", "v_bar", r"$\bar v$", "m/s"),
    ("/observer/error", "omega_bar", r"$\bar\omega$", "rad/s"),
    ("/observer/error", "theta_bar", r"$\bar\theta$", "rad"),
    ("/observer/error", "r_v_bar", r"$\bar r_v$", "1"),
    ("/regulation/error", "x_err", r"$\tilde x$", "m"),
    ("/regulation/error", "y_err", r"$\tilde y$", "m"),
    ("/regulation/error", "theta_err", r"$\tilde\theta$", "rad"),
)


@dataclass(frozen=True)
class SignalMetrics:
    name: str
    label: str
    unit: str
    initial: float
    peak: float
    rms_after: float  # RMS after the transient (after t_2pct, or the second half if never)
    t_2pct: float | None  # last time |s| ≥ 2 % of |s(0)|; None if it never settles
    t_1e6: float | None  # same for 1e-6 of |s(0)|
    fit: ExpFit | None


@dataclass(frozen=True)
class MCSignalStats:
    """One signal of a Monte Carlo file at its final tick, over the runs."""

    name: str
    unit: str
    p50: float
    p95: float
    max_abs: float


def settling_time(t: np.ndarray, magnitude: np.ndarray, fraction: float) -> float | None:
    """The time after which |s| stays below ``fraction``·|s(0)|; None if it ends above."""
    level = fraction * magnitude[0]
    above = np.nonzero(magnitude >= level)[0]
    if level <= 0 or not len(above):
        return float(t[0]) if level > 0 else None
    last = above[-1]
    return None if last == len(t) - 1 else float(t[last + 1])


def signal_metrics(t: np.ndarray, y: np.ndarray, name: str, label: str, unit: str) -> SignalMetrics:
    magnitude = np.abs(y)
    t_2 = settling_time(t, magnitude, 0.02)
    after = t >= (t_2 if t_2 is not None else t[0] + 0.5 * (t[-1] - t[0]))
    return SignalMetrics(
        name=name,
        label=label,
        unit=unit,
        initial=float(y[0]),
        peak=float(magnitude.max()),
        rms_after=float(np.sqrt(np.mean(y[after] ** 2))),
        t_2pct=t_2,
        t_1e6=settling_time(t, magnitude, 1e-6),
        fit=fit_exponential(t, magnitude),
    )


def run_metrics(run: RunFile) -> list[SignalMetrics]:
    """Metrics of every error signal the run has, in the paper's order."""
    out = []
    for topic, field, label, unit in SIGNALS:
        if run.has(topic, field):
            data = run.signals(topic)
            out.append(signal_metrics(data["t"], data[field], field, label, unit))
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
