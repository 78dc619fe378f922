"""The simulated wheel encoders and gyro (``spec.sensors``, docs/design.md §Simulated sensors).

- **Wheel angles.** The paper's robot rolls without slipping, so its wheels turn by
  φ_R = (s + b·(θ − θ(0)))/r and φ_L = (s − b·(θ − θ(0)))/r, with s = ∫v dt the arc length
  (r the wheel radius, b the half axle). s is integrated with the plant by the same RK4
  steps, as a state that nothing feeds back on: over a step, s gains
  dt·v + dt²/6·(k1 + k2 + k3) of v̇'s first three stages (:func:`arc_step`).
- **Encoders.** At each sample t_i = i·T (T = 1/``rate_hz``), the counts are
  c = ⌊φ·N/(2π)⌋ (N ``counts_per_rev``), the measured angle c·2π/N, and from the second
  sample on the wheel speed (c_i − c_(i−1))·2π/(N·T), as a JointState's velocity is computed
  on a robot. The speeds go to the observer (``measure``) at t_i.
- **Gyro.** At each sample, ω + bias + σ·w_j with w_j standard normal from its own stream,
  ``SeedSequence(seed).spawn(3)[2]`` (the pose noise has the first child, the multisine the
  second), so adding a gyro changes no other draw, and run j replays alone.

A sample at a step shared with a pose correction comes after it; wheel speeds before the
gyro, as in an estimate.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from .numba_jit import jit
from .observers import calls as observer
from .observers.measurements import GYRO, WHEEL_SPEEDS
from .params import N_PLANT, TH

SensorParams = namedtuple(
    "SensorParams", ("wheel_steps", "step_angle", "inv_r", "b", "wheel_dt", "gyro_steps", "bias")
)
# The sensors' running values (an array the kernel keeps between blocks): the arc length s,
# θ(0), the measured wheel angles, the latest wheel speeds and gyro reading.
ARC, THETA0, PHI_R, PHI_L, PHI_DOT_R, PHI_DOT_L, GYRO_OMEGA = range(7)
N_SENSED = 7


def sensor_params(spec) -> SensorParams:
    """The kernel's view of ``spec.sensors`` (steps 0: no such sensor)."""
    dt, s = spec.integrator.dt, spec.sensors
    r, b = float(spec.robot.wheel_radius), float(spec.robot.half_axle)
    wheel = s.wheel_encoders
    gyro = s.gyro
    wheel_steps = round(1.0 / (dt * wheel.rate_hz)) if wheel else 0
    return SensorParams(
        wheel_steps,
        2.0 * math.pi / wheel.counts_per_rev if wheel else 1.0,
        1.0 / r,
        b,
        1.0 / wheel.rate_hz if wheel else 1.0,
        round(1.0 / (dt * gyro.rate_hz)) if gyro else 0,
        float(gyro.bias) if gyro else 0.0,
    )


def sensed_start(theta0: float) -> np.ndarray:
    out = np.zeros(N_SENSED)
    out[THETA0] = theta0
    return out


class GyroNoise:
    """σ·w_j of gyro sample j, served in increasing windows (as the pose noise's rows)."""

    def __init__(self, spec) -> None:
        gyro = spec.sensors.gyro
        self._std = float(gyro.std) if gyro else 0.0
        seq = np.random.SeedSequence(spec.seed).spawn(3)[2]
        self._rng = np.random.Generator(np.random.PCG64(seq))
        self._next = 0
        self._held = np.zeros(0)

    def window(self, j_lo: int, j_hi: int) -> np.ndarray:
        """Samples ``j_lo … j_hi`` (inclusive; empty if j_hi < j_lo), never going back."""
        start = self._next - len(self._held)
        keep = self._held[max(j_lo - start, 0) :]
        missing = j_hi + 1 - self._next
        if missing > 0:
            keep = np.concatenate([keep, self._rng.standard_normal(missing) * self._std])
            self._next = j_hi + 1
        self._held = keep
        first = self._next - len(keep)
        return keep[max(j_lo - first, 0) : max(j_hi + 1 - first, 0)]


@jit
def arc_step(dt, v, k1, k2, k3):
    """The arc length's RK4 increment over a step from v, with v̇'s first three stages."""
    return dt * v + dt * dt / 6.0 * (k1[3] + k2[3] + k3[3])


@jit
def sense(k, state, arc, sensed, sp, gyro, g0, p):
    """The samples of step k's instant (those sensors whose period k is a multiple of): the
    readings into ``sensed``, the observer's state after taking them; and whether that
    succeeded. ``gyro`` holds σ·w_j from sample g0."""
    ok = True
    if sp.wheel_steps > 0 and k % sp.wheel_steps == 0:
        turn = sp.b * (state[TH] - sensed[THETA0])
        phi_r = math.floor((arc + turn) * sp.inv_r / sp.step_angle) * sp.step_angle
        phi_l = math.floor((arc - turn) * sp.inv_r / sp.step_angle) * sp.step_angle
        if k > 0:
            sensed[PHI_DOT_R] = (phi_r - sensed[PHI_R]) / sp.wheel_dt
            sensed[PHI_DOT_L] = (phi_l - sensed[PHI_L]) / sp.wheel_dt
            z = (sensed[PHI_DOT_R], sensed[PHI_DOT_L])
            o, ok = observer.measure(p, state[N_PLANT:], WHEEL_SPEEDS, z)
            state = state[:N_PLANT] + o
        sensed[PHI_R], sensed[PHI_L] = phi_r, phi_l
    if ok and sp.gyro_steps > 0 and k % sp.gyro_steps == 0:
        sensed[GYRO_OMEGA] = state[4] + sp.bias + gyro[k // sp.gyro_steps - g0]
        o, ok = observer.measure(p, state[N_PLANT:], GYRO, (sensed[GYRO_OMEGA], 0.0))
        state = state[:N_PLANT] + o
    return state, ok
