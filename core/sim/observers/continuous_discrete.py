"""The continuous-discrete extended Kalman filter that ``ekf`` and ``kinematic-ekf`` share
(Simon, *Optimal State Estimation*, ch. 13; docs/design.md §Kalman filters).

State x̂ = (X̂, Ŷ, θ̂, v̂, ω̂) and its covariance P, propagated between measurements by

    x̂̇ = f(x̂, u),   Ṗ = F·P + P·Fᵀ + Q_c,   F = ∂f/∂x̂,   Q_c = diag(0, 0, 0, q_v, q_ω)

(u is an input: F does not differentiate the controller), with

    f = (cos θ̂·v̂, sin θ̂·v̂, ω̂, u1 − f̂_v(v̂), u2 − f̂_ω(ω̂))

where f̂_v, f̂_ω are the model's friction (zero for the kinematic filter's random walk, and
then u is not used). F is sparse: its rows are (0, 0, −sin θ̂·v̂, cos θ̂, 0),
(0, 0, cos θ̂·v̂, sin θ̂, 0), (0, 0, 0, 0, 1), (0, 0, 0, −f̂_v′(v̂), 0) and
(0, 0, 0, 0, −f̂_ω′(ω̂)), so Ṗ is written out from them (:func:`covariance_rate`).

At a measurement z = (x_m, y_m, θ_m), with H = [I₃ 0] (:func:`correct`):

    ỹ = z − (X̂, Ŷ, θ̂), its angle wrapped to (−π, π]
    S = H·P·Hᵀ + R,   K = P·Hᵀ·S⁻¹,   x̂ ← x̂ + K·ỹ,   NIS = ỹᵀ·S⁻¹·ỹ
    P ← (I − K·H)·P·(I − K·H)ᵀ + K·R·Kᵀ     (Joseph form), then (P + Pᵀ)/2

The filter's state tuple is x̂, then P's upper triangle row by row (15 numbers, so P is
symmetric by construction), then the latest NIS (held between measurements; 0 at the start,
when x̂'s pose is the first measurement itself) and the latest correction's innovation, for
the innovation tests (:data:`~.kalman_algebra.TAIL`: e = L⁻¹·ỹ with S = L·Lᵀ, its NIS,
ln det S, the count of corrections). A correction fails (and the run ends
diverged) if S is not positive definite or the corrected P not positive semi-definite
(:func:`positive_semidefinite`: with the paper's shared noise R is singular, and so is P
after a correction).
"""

from __future__ import annotations

import math
from typing import Literal, cast

import numpy as np
from pydantic import Field

from ...signals import ROW
from ...spec.fields import InitialEstimate, Model, ObserverSpec, num
from ..numba_jit import jit
from .base import Knob, Observer
from .kalman_algebra import (
    N_MEAN,
    N_TAIL,
    TAIL,
    TAIL_AT,
    ZERO_TAIL,
    innovation_tail,
    inverse3,
    mul,
    pack,
    positive_semidefinite,
    unpack,
    wrap,
)
from .measurements import MEASUREMENT_FIELDS, Measurements, measure, measurement_params

NIS = TAIL_AT  # index of the held NIS in the state tuple
STATES = (
    "x_hat", "y_hat", "theta_hat", "v_hat", "omega_hat",
    "P_xx", "P_xy", "P_xtheta", "P_xv", "P_xomega", "P_yy", "P_ytheta", "P_yv", "P_yomega",
    "P_thetatheta", "P_thetav", "P_thetaomega", "P_vv", "P_vomega", "P_omegaomega", *TAIL,
)  # fmt: skip
FIELDS = frozenset(
    {"theta_hat", "x_hat", "y_hat", "sigma_v", "sigma_omega", "nis", "theta_bar", "nees"}
)


class ProcessNoise(Model):
    v: float = num("q_v, the spectral density of v̂'s random input [m²/s³]", ge=0)
    omega: float = num("q_ω, the spectral density of ω̂'s random input [rad²/s³]", ge=0)


class MeasurementNoise(Model):
    x: float = num("σ_x, the standard deviation of x_m [m]", ge=0)
    y: float = num("σ_y, the standard deviation of y_m [m]", ge=0)
    theta: float = num("σ_θ, the standard deviation of θ_m [rad]", ge=0)
    shared: bool = Field(
        False, description="true: one noise added to x, y and θ (R = σσᵀ), as the paper's"
    )


class InitialStd(Model):
    x: float = num("√P(0) of X̂ [m]", gt=0)
    y: float = num("√P(0) of Ŷ [m]", gt=0)
    theta: float = num("√P(0) of θ̂ [rad]", gt=0)
    v: float = num("√P(0) of v̂ [m/s]", gt=0)
    omega: float = num("√P(0) of ω̂ [rad/s]", gt=0)


# Defaults marked chosen (docs/design.md §Kalman filters): the pose's uncertainty that of one
# measurement of the paper's noise ten times over, the velocities' of the order of the
# robot's speeds; updates as often as the paper's noise is drawn.
INITIAL_STD = InitialStd(x=0.1, y=0.1, theta=0.1, v=1.0, omega=1.0)
UPDATE_HZ = 1000.0


def process_noise_field(default: ProcessNoise):
    """The ``process_noise`` key of a filter, its default chosen by the filter."""
    return Field(default, description="Q_c = diag(0, 0, 0, q_v, q_ω), chosen")


class FilterSpec(ObserverSpec):
    """The keys both filters have (docs/spec.md)."""

    measurement_noise: Literal["auto"] | MeasurementNoise = Field(
        "auto",
        description="R: 'auto' (the run's own noise: its standard deviation on its targets, "
        "shared if it is) or the standard deviations of x_m, y_m, θ_m",
    )
    initial_estimate: InitialEstimate = Field(
        InitialEstimate(v=0.0, omega=0.0),
        description="v̂(0), ω̂(0); the pose starts at the first measurement",
    )
    initial_std: InitialStd = Field(INITIAL_STD, description="P(0) = diag(initial_std²), chosen")
    measurements: Measurements = Field(
        Measurements(),
        description="what the filter corrects with: the pose (R: measurement_noise), wheel "
        "speeds and gyro (a recording's, or the run's sensors), twist (a recording's); "
        "docs/design.md §Measurements of a filter",
    )
    update_hz: float = Field(
        UPDATE_HZ,
        gt=0,
        description="corrections per second when the run has no noise draws [Hz]; with "
        "noise, one at every draw, and in an estimate one at every pose sample",
    )


def measurement_sigma(spec) -> tuple[tuple[float, float, float], bool]:
    """σ_x, σ_y, σ_θ and whether one noise is shared: the spec's, or with ``auto`` the run's
    own noise (σ = std, or half_width/√3 for uniform noise; 0 off its targets)."""
    given = spec.observer.measurement_noise
    if given != "auto":
        return (given.x, given.y, given.theta), given.shared
    noise = spec.noise
    sigma = noise.sigma
    sigmas = tuple(sigma if t in noise.targets else 0.0 for t in ("x", "y", "theta"))
    return cast("tuple[float, float, float]", sigmas), noise.shared


def pose_dof(spec) -> int:
    """The degrees of freedom of the pose's innovation: the rank of R, 1 when one noise is
    shared by the targets (the paper's), else the number of targets with σ > 0 (at least
    1). A direction R leaves exact is one P collapses onto after the first corrections, and
    its innovation is ≈ 0 (docs/design.md §Innovation tests)."""
    sigma, shared = measurement_sigma(spec)
    nonzero = sum(1 for s in sigma if s > 0)
    return max(min(nonzero, 1) if shared else nonzero, 1)


def check(spec) -> tuple[str, str] | None:
    """A spec this filter cannot run at all: none (the measurements' own model refuses a
    filter that cannot see v)."""
    return None


def check_simulated(spec) -> tuple[str, str] | None:
    """A spec this filter cannot run in a simulation: ``auto`` without noise to take R
    from, updates that do not fall on the time grid, or measurements a simulated run does
    not make (the pose, and the sensors of ``spec.sensors``; on a recording each kind is
    read from its topic)."""
    o = spec.observer
    unmade = o.measurements.kinds - {"pose"} - spec.sensors.kinds
    if unmade:
        return (
            "observer.measurements",
            f"a simulated run measures the pose and what spec.sensors adds, not "
            f"{', '.join(sorted(unmade))}: add the sensor, or estimate over a recording "
            "that has it (diffobs estimate)",
        )
    if o.measurement_noise == "auto":
        if spec.noise.kind == "none" or max(measurement_sigma(spec)[0]) == 0.0:
            return (
                "observer.measurement_noise",
                "'auto' takes R from the run's noise, and this run has none; give "
                "{x: σ_x, y: σ_y, theta: σ_θ} [m, m, rad]",
            )
    if spec.noise.kind == "none":
        per_update = 1.0 / (spec.integrator.dt * o.update_hz)
        if abs(per_update - round(per_update)) > 1e-9 * per_update or round(per_update) < 1:
            return (
                "observer.update_hz",
                f"{o.update_hz!r} Hz does not fit the step dt = {spec.integrator.dt!r} s: "
                "1/(dt·update_hz) must be a whole number",
            )
    return None


def uses(spec) -> frozenset[str]:
    """The measurements this filter corrects with."""
    return spec.observer.measurements.kinds


def start(spec, first) -> tuple[float, ...]:
    """x̂(0) = (x_m(0), y_m(0), θ_m(0), v̂(0), ω̂(0)) with the spec's ``initial_estimate``,
    P(0) = diag(``initial_std``²), the tail 0 (NIS 0, no correction yet)."""
    o = spec.observer
    x, y, th = (float(value) for value in first)
    e, d = o.initial_estimate, o.initial_std
    s = [float(value) ** 2 for value in (d.x, d.y, d.theta, d.v, d.omega)]
    return (
        x, y, th, float(e.v), float(e.omega),
        s[0], 0.0, 0.0, 0.0, 0.0, s[1], 0.0, 0.0, 0.0, s[2], 0.0, 0.0, s[3], 0.0, s[4],
    ) + ZERO_TAIL  # fmt: skip


@jit
def filter_state(p, o):
    """x̂ and P's upper triangle: the state less its tail."""
    return o[:TAIL_AT]


def update_hz(spec) -> float:
    return spec.observer.update_hz


def measurement_covariance(sigma, shared: bool) -> tuple[float, ...]:
    """R's upper triangle (xx, xy, xθ, yy, yθ, θθ) from the standard deviations: σσᵀ when one
    noise is shared by the targets (it is then singular), else diag(σ²)."""
    sx, sy, st = (float(value) for value in sigma)
    if shared:
        return sx * sx, sx * sy, sx * st, sy * sy, sy * st, st * st
    return sx * sx, 0.0, 0.0, sy * sy, 0.0, st * st


@jit
def prepare(p, o):
    """cos θ̂, sin θ̂."""
    return math.cos(o[2]), math.sin(o[2])


@jit
def estimate(p, o, aux, m):
    """v̂, ω̂: the filter's mean."""
    return o[3], o[4]


@jit
def covariance_rate(o, aux, e, g, q_v, q_w):
    """Ṗ = F·P + P·Fᵀ + Q_c as P's upper triangle, for F's rows of the module's docstring
    with e = −f̂_v′(v̂), g = −f̂_ω′(ω̂)."""
    c, s = aux
    v = o[3]
    a, b, cc, d = -s * v, c, c * v, s
    # P's entries that (F·P) reads: rows 2, 3, 4 of P (P₀₀, P₀₁, P₁₁ are not)
    p02, p03, p04 = o[7], o[8], o[9]
    p12, p13, p14 = o[11], o[12], o[13]
    p22, p23, p24, p33, p34, p44 = o[14], o[15], o[16], o[17], o[18], o[19]
    # (F·P)'s rows: r0 = a·P₂ + b·P₃, r1 = c·P₂ + d·P₃, r2 = P₄, r3 = e·P₃, r4 = g·P₄
    r00, r01, r02 = a * p02 + b * p03, a * p12 + b * p13, a * p22 + b * p23
    r03, r04 = a * p23 + b * p33, a * p24 + b * p34
    r10, r11, r12 = cc * p02 + d * p03, cc * p12 + d * p13, cc * p22 + d * p23
    r13, r14 = cc * p23 + d * p33, cc * p24 + d * p34
    r20, r21, r22, r23, r24 = p04, p14, p24, p34, p44
    r30, r31, r32, r33, r34 = e * p03, e * p13, e * p23, e * p33, e * p34
    r40, r41, r42, r43, r44 = g * p04, g * p14, g * p24, g * p34, g * p44
    return (
        2.0 * r00, r01 + r10, r02 + r20, r03 + r30, r04 + r40,
        2.0 * r11, r12 + r21, r13 + r31, r14 + r41,
        2.0 * r22, r23 + r32, r24 + r42,
        2.0 * r33 + q_v, r34 + r43,
        2.0 * r44 + q_w,
    )  # fmt: skip


@jit
def correct(o, m, r):
    """The state corrected by the measurement m = (x_m, y_m, θ_m, …) with R's upper triangle
    r (module docstring), and whether the correction succeeded."""
    x, cov = unpack(o)
    big_r = np.empty((3, 3))
    big_r[0, 0], big_r[0, 1], big_r[0, 2] = r[0], r[1], r[2]
    big_r[1, 0], big_r[1, 1], big_r[1, 2] = r[1], r[3], r[4]
    big_r[2, 0], big_r[2, 1], big_r[2, 2] = r[2], r[4], r[5]
    s = cov[:3, :3] + big_r
    s_inv, ok = inverse3(s)
    if not ok:
        return o, False
    innovation = np.array([m[0] - x[0], m[1] - x[1], wrap(m[2] - x[2])])
    gain = mul(cov[:, :3], s_inv)
    x = x + mul(gain, innovation.reshape(3, 1))[:, 0]
    nis = mul(innovation.reshape(1, 3), mul(s_inv, innovation.reshape(3, 1)))[0, 0]
    a = np.eye(N_MEAN)
    a[:, :3] -= gain
    cov = mul(mul(a, cov), a.T) + mul(mul(gain, big_r), gain.T)
    if not positive_semidefinite(0.5 * (cov + cov.T)):
        return o, False
    return pack(x, cov, innovation_tail(o, 0, innovation, s, nis, nis)), True


@jit
def update(p, o, m):
    """The correction (:func:`correct`) with R from the filter's parameters ``r_*``, if the
    filter corrects with the pose."""
    if p.use_pose < 0.5:
        return o, True
    return correct(o, m, (p.r_xx, p.r_xy, p.r_xt, p.r_yy, p.r_yt, p.r_tt))


@jit
def log(p, o, aux, m, v_hat, w_hat, truth, row):
    """The filter's fields: x̂, ŷ, θ̂, σ_v, σ_ω, NIS; θ̄ = θ̂ − θ and the NEES of (v, ω),
    ēᵀ·P_vω⁻¹·ē with ē = (v̂ − v, ω̂ − ω); the 3D view draws (X̂, Ŷ, θ̂); the latest
    correction's innovation into the columns the innovation tests read (no channel's)."""
    p33, p34, p44 = o[17], o[18], o[19]
    ev, ew = v_hat - truth[3], w_hat - truth[4]
    det = p33 * p44 - p34 * p34
    row[ROW.x_hat] = o[0]
    row[ROW.y_hat] = o[1]
    row[ROW.theta_hat] = o[2]
    row[ROW.sigma_v] = math.sqrt(p33)
    row[ROW.sigma_omega] = math.sqrt(p44)
    row[ROW.nis] = o[NIS]
    row[ROW.theta_bar] = o[2] - truth[2]
    row[ROW.nees] = (p44 * ev * ev - 2.0 * p34 * ev * ew + p33 * ew * ew) / det
    row[ROW.x_est] = o[0]
    row[ROW.y_est] = o[1]
    row[ROW.theta_est] = o[2]
    for j in range(N_TAIL - 1):
        row[ROW.innovation_kind + j] = o[NIS + 1 + j]


NOISE_FIELDS = ("q_v", "q_w", "r_xx", "r_xy", "r_xt", "r_yy", "r_yt", "r_tt",
                *MEASUREMENT_FIELDS)  # fmt: skip


def noise_params(spec) -> tuple[float, ...]:
    """q_v, q_ω, R's six entries (:func:`measurement_covariance`) and the other
    measurements' (:func:`~.measurements.measurement_params`): the end of every filter's
    parameters, named :data:`NOISE_FIELDS`."""
    q = spec.observer.process_noise
    return (
        float(q.v), float(q.omega), *measurement_covariance(*measurement_sigma(spec)),
        *measurement_params(spec),
    )  # fmt: skip


def filter_observer(**own) -> Observer:
    """The declaration of a continuous-discrete filter: its states, fields, start, update,
    measurements, log and checks are this module's; ``own`` gives the rest (kind, spec,
    params, rates, and ``needs``: the torques for a filter on the model)."""
    return Observer(
        states=STATES, fields=FIELDS, start=start, prepare=prepare, estimate=estimate,
        log=log, update=update, update_hz=update_hz, check=check, filter_state=filter_state,
        check_simulated=check_simulated, measure=measure, uses=uses,
        can_use=frozenset({"pose", "wheel_speeds", "gyro", "twist"}),
        needs_one_of=frozenset({"pose", "wheel_speeds", "twist"}), tunable=PROCESS_KNOBS, **own,
    )  # fmt: skip


# diffobs tune's search (docs/design.md §Tuning): q_v and q_ω, each over fourteen decades.
PROCESS_KNOBS = (
    Knob(("observer.process_noise.v",), 1e-10, 1e4),
    Knob(("observer.process_noise.omega",), 1e-10, 1e4),
)
