"""The recorded signals put on the estimate's clock: its origin, its log ticks, the arrays the
compiled observer reads, and the truth resampled at the ticks.

- The estimate spans the time both the pose and the torques cover: from the later of their
  first samples (the origin, t = 0 in the output) to the earlier of their last ones, in log
  ticks of the spec's rate.
- θ_m is the pose's heading made continuous, on the 2π branch nearest the heading the
  observer declares (``heading_near``: the I&I observer's ``initial.theta_hat``, whose
  ω̂ = ω_I + a1·θ_m and θ̄ = θ̂ − θ_m see the branch), else the first sample's.
- u = M⁻¹·B·τ (eq. 2 solved for u): u1 = (τ1 + τ2)/(r·m), u2 = 2R·(τ1 − τ2)/(r·I).
- The truth is interpolated linearly at the ticks it spans (its heading continuous, on the
  pose's branch); ticks outside its span have no truth.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputFileError
from ..sim.observers import observer_of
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


def to_u(spec: Spec, tau1: np.ndarray, tau2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """u1, u2 = M⁻¹·B·τ with M = diag(m, I), B = (1/r)·[[1, 1], [2R, −2R]]."""
    r = spec.robot
    u1 = (tau1 + tau2) / (r.wheel_radius * r.mass)
    u2 = 2.0 * r.half_axle * (tau1 - tau2) / (r.wheel_radius * r.inertia)
    return u1, u2


def prepare(
    path: str, spec: Spec, pose: Series, effort: Series, truth: Series | None, tick_ns: int
) -> Inputs:
    origin = int(max(pose.t_ns[0], effort.t_ns[0]))
    end = int(min(pose.t_ns[-1], effort.t_ns[-1]))
    if end - origin < tick_ns:
        raise InputFileError(
            path,
            f"{pose.topic} ({_span(pose)}) and {effort.topic} ({_span(effort)}) overlap for "
            f"{max(end - origin, 0) / 1e9:g} s, less than one log period "
            f"({tick_ns / 1e9:g} s): nothing to estimate",
        )
    n_ticks = (end - origin) // tick_ns + 1
    near = observer_of(spec).heading_near(spec)
    theta_m = continuous(pose.column("theta"), near)
    pose_arr = np.column_stack([pose.column("x"), pose.column("y"), theta_m])
    tau1, tau2 = effort.column("tau1"), effort.column("tau2")
    u1, u2 = to_u(spec, tau1, tau2)
    truth_at, covered = None, None
    if truth is not None:
        truth_at, covered = _resample(truth, pose, theta_m, origin, n_ticks, tick_ns)
    return Inputs(
        origin_ns=origin,
        n_ticks=int(n_ticks),
        tick_ns=tick_ns,
        pose_t=pose.t_ns - origin,
        pose=np.ascontiguousarray(pose_arr),
        input_t=effort.t_ns - origin,
        inputs=np.ascontiguousarray(np.column_stack([u1, u2, tau1, tau2])),
        truth=truth_at,
        covered=covered,
    )


def _span(series: Series) -> str:
    return f"{series.t_ns[0] / 1e9:.9g} s to {series.t_ns[-1] / 1e9:.9g} s"


def _resample(truth, pose, theta_m, origin, n_ticks, tick_ns):
    ticks = origin + np.arange(n_ticks, dtype=np.int64) * tick_ns
    x = (truth.t_ns - origin).astype(float)  # whole ns: exact in float64 for 104 days
    at = (ticks - origin).astype(float)
    covered = (ticks >= truth.t_ns[0]) & (ticks <= truth.t_ns[-1])
    theta_pose = np.interp(
        float(truth.t_ns[0] - origin), (pose.t_ns - origin).astype(float), theta_m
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
