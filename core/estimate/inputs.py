"""The recorded signals put on the estimate's clock: its origin, its log ticks, the arrays the
compiled observer reads, and the truth resampled at the ticks.

- The estimate spans the time the held signals cover (the pose and the torques, those it
  reads; without either, the other measurements): from the latest of their first samples
  (the origin, t = 0 in the output) to the earliest of their last ones, in log ticks of the
  spec's rate. The other measurements correct where they have samples. A signal the
  observer does not read is absent: no pose (held at the origin, not written), no torques
  (u = 0, not written).
- The other measurements (wheel speeds, gyro, twist) are events, in time order (at one
  instant by kind: wheel speeds, gyro, twist); of those before the origin the latest of
  each kind is kept, at t = 0.
- θ_m is the pose's heading made continuous, on the 2π branch nearest the heading the
  observer declares (``heading_near``: the I&I observer's ``initial.theta_hat``, whose
  ω̂ = ω_I + a1·θ_m and θ̄ = θ̂ − θ_m see the branch), else the first sample's.
- u = M⁻¹·B·τ (eq. 2 solved for u): u1 = (τ1 + τ2)/(r·m), u2 = 2R·(τ1 − τ2)/(r·I).
- The truth is interpolated linearly at the ticks it spans (its heading continuous, on the
  pose's branch); ticks outside its span have no truth.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputFileError
from ..sim.observers import observer_of
from ..sim.observers.measurements import EVENT_CODE
from ..spec.model import Spec
from .series import Series, continuous


@dataclass(frozen=True)
class Inputs:
    origin_ns: int  # the recording's time of t = 0
    n_ticks: int
    tick_ns: int
    pose_t: np.ndarray  # int64 ns from the origin
    pose: np.ndarray  # (n, 3): x_m, y_m, θ_m (continuous)
    input_t: np.ndarray
    inputs: np.ndarray  # (m, 4): u1, u2, τ1, τ2
    truth: np.ndarray | None  # (n_ticks, 5): x, y, θ, v, ω at the ticks (NaN outside its span)
    covered: np.ndarray | None  # bool per tick: the truth spans it
    events_t: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    events_kind: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    events_z: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    has_pose: bool = True
    has_torques: bool = True

    @property
    def pose_interval(self) -> float:
        """Δ [s], the pose's median sample interval (the log tick without a pose)."""
        if not self.has_pose or len(self.pose_t) < 2:
            return self.tick_ns / 1e9
        return float(np.median(np.diff(self.pose_t))) / 1e9


def to_u(spec: Spec, tau1: np.ndarray, tau2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """u1, u2 = M⁻¹·B·τ with M = diag(m, I), B = (1/r)·[[1, 1], [2R, −2R]]."""
    r = spec.robot
    u1 = (tau1 + tau2) / (r.wheel_radius * r.mass)
    u2 = 2.0 * r.half_axle * (tau1 - tau2) / (r.wheel_radius * r.inertia)
    return u1, u2


def inputs_on_clock(
    path: str,
    spec: Spec,
    pose: Series | None,
    effort: Series | None,
    truth: Series | None,
    tick_ns: int,
    measured: dict[str, Series] | None = None,
) -> Inputs:
    """The inputs on the estimate's clock; ``measured`` holds the other measurements by kind
    (their first columns the values :mod:`~diffobs.core.sim.observers.measurements` takes)."""
    measured = measured or {}
    held = [s for s in (pose, effort) if s is not None]
    read = held or list(measured.values())
    origin = int(max(s.t_ns[0] for s in read))
    end = int(min(s.t_ns[-1] for s in read))
    if end - origin < tick_ns:
        spans = " and ".join(f"{s.topic} ({_span(s)})" for s in read)
        raise InputFileError(
            path,
            f"{spans} overlap for {max(end - origin, 0) / 1e9:g} s, less than one log period "
            f"({tick_ns / 1e9:g} s): nothing to estimate",
        )
    n_ticks = (end - origin) // tick_ns + 1
    zero = np.zeros(1, dtype=np.int64)
    if pose is not None:
        near = observer_of(spec).heading_near(spec)
        theta_m = continuous(pose.column("theta"), near)
        pose_t = pose.t_ns - origin
        pose_arr = np.column_stack([pose.column("x"), pose.column("y"), theta_m])
    else:
        theta_m, pose_t, pose_arr = None, zero, np.zeros((1, 3))
    if effort is not None:
        tau1, tau2 = effort.column("tau1"), effort.column("tau2")
        u1, u2 = to_u(spec, tau1, tau2)
        input_t, inputs = effort.t_ns - origin, np.column_stack([u1, u2, tau1, tau2])
    else:
        input_t, inputs = zero, np.zeros((1, 4))
    truth_at, covered = None, None
    if truth is not None:
        truth_at, covered = _resample(truth, pose, theta_m, origin, n_ticks, tick_ns)
    ev_t, ev_kind, ev_z = _events(measured, origin)
    return Inputs(
        origin_ns=origin,
        n_ticks=int(n_ticks),
        tick_ns=tick_ns,
        pose_t=pose_t,
        pose=np.ascontiguousarray(pose_arr),
        input_t=input_t,
        inputs=np.ascontiguousarray(inputs),
        truth=truth_at,
        covered=covered,
        events_t=ev_t,
        events_kind=ev_kind,
        events_z=ev_z,
        has_pose=pose is not None,
        has_torques=effort is not None,
    )


def _events(measured: dict[str, Series], origin: int):
    """The measurements' samples as events from the origin on (module docstring)."""
    times, kinds, values = [], [], []
    for kind, code in EVENT_CODE.items():
        series = measured.get(kind)
        if series is None:
            continue
        t = series.t_ns - origin
        first = max(int(np.searchsorted(t, 0, side="right")) - 1, 0)
        t = np.maximum(t[first:], 0)
        z = np.zeros((len(t), 2))
        width = 1 if kind == "gyro" else 2
        z[:, :width] = series.values[first:, :width]
        times.append(t)
        kinds.append(np.full(len(t), code, dtype=np.int64))
        values.append(z)
    if not times:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 2))
    t, k, z = np.concatenate(times), np.concatenate(kinds), np.concatenate(values)
    order = np.lexsort((k, t))
    return (np.ascontiguousarray(t[order]), np.ascontiguousarray(k[order]),
            np.ascontiguousarray(z[order]))  # fmt: skip


def _span(series: Series) -> str:
    return f"{series.t_ns[0] / 1e9:.9g} s to {series.t_ns[-1] / 1e9:.9g} s"


def _resample(truth, pose, theta_m, origin, n_ticks, tick_ns):
    ticks = origin + np.arange(n_ticks, dtype=np.int64) * tick_ns
    x = (truth.t_ns - origin).astype(float)  # whole ns: exact in float64 for 104 days
    at = (ticks - origin).astype(float)
    covered = (ticks >= truth.t_ns[0]) & (ticks <= truth.t_ns[-1])
    theta_pose = (
        None
        if pose is None
        else np.interp(float(truth.t_ns[0] - origin), (pose.t_ns - origin).astype(float), theta_m)
    )
    columns = []
    for name in ("x", "y", "theta", "v", "omega"):
        values = truth.column(name)
        if name == "theta":
            values = continuous(values, theta_pose)
        column = np.interp(at, x, values)
        column[~covered] = np.nan
        columns.append(column)
    return np.column_stack(columns), covered
