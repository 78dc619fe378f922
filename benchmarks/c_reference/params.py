"""A spec's parameters and initial state as the C reference takes them."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from diffobs.core import Spec

from .build import (
    FINITE_DIFFERENCE,
    IMMERSION_INVARIANCE,
    OUTPUT_FEEDBACK,
    POSITION_FEEDBACK,
    STATE_FEEDBACK,
    Params,
)

_CONTROLLERS = {
    "position-feedback": POSITION_FEEDBACK,
    "output-feedback": OUTPUT_FEEDBACK,
    "state-feedback": STATE_FEEDBACK,
}
_OBSERVERS = {"immersion-invariance": IMMERSION_INVARIANCE, "finite-difference": FINITE_DIFFERENCE}


def params_of(spec: Spec) -> Params:
    """The :class:`~.build.Params` of ``spec``: robot, plant friction, observer gains and
    switches, the observer's friction belief (``spec.observer_friction``, which the
    controller's friction compensation uses too), controller kind, gains, target and
    excitation, and the finite-difference cut-off ω_c = 2π·cutoff_hz. Fields a controller or
    observer kind does not use are 0 (position-feedback: no target, gains, excitation or
    friction compensation)."""
    r, f, o = spec.robot, spec.friction, spec.observer
    b, c = spec.observer_friction, spec.controller
    fd = o.kind == "finite-difference"
    if c.kind not in _CONTROLLERS:  # the open-loop excitation: not in reference.c
        raise ValueError(f"the C reference has no {c.kind} controller")
    p = Params(
        mass=r.mass, inertia=r.inertia, wheel_r=r.wheel_radius, half_axle=r.half_axle,
        fv1=f.fv1, fv2=f.fv2, alpha1=f.alpha1, fw1=f.fw1, fw2=f.fw2, alpha2=f.alpha2,
        a1=0.0 if fd else o.a1, a3=0.0 if fd else o.a3, lambda5=0.0 if fd else o.lambda5,
        coulomb=0 if fd else int(o.coulomb), scaling=0 if fd else int(o.dynamic_scaling),
        ofv1=b.fv1, ofv2=b.fv2, oalpha1=b.alpha1, ofw1=b.fw1, ofw2=b.fw2, oalpha2=b.alpha2,
        ctrl_kind=_CONTROLLERS[c.kind],
        obs_kind=_OBSERVERS[o.kind],
    )  # fmt: skip
    if fd:
        p.w_c = 2.0 * math.pi * o.cutoff_hz
    if c.kind == "position-feedback":
        p.kx, p.kc = c.kx, c.kc
    else:
        g, e = c.gains, c.excitation
        p.x_d, p.y_d, p.theta_d = c.target.x, c.target.y, c.target.theta
        p.p_v, p.d_v, p.p_w, p.d_w, p.k_i = g.p_v, g.d_v, g.p_omega, g.d_omega, g.K_I
        p.exc_a, p.exc_w, p.exc_phi = e.amplitude, e.omega, e.phase
        p.fric_comp = int(c.friction_compensation)
    return p


def initial_of(
    spec: Spec, first_noise: Sequence[float] | np.ndarray = (0.0, 0.0, 0.0)
) -> np.ndarray:
    """s(0), the nine states x, y, θ, v, ω, v_I, ω_I, θ̂, r_v, as the project's kernel starts.

    With ``dynamic_scaling: false`` r_v is 1 from the start. finite-difference starts its
    filter states (in the v_I, ω_I, θ̂ slots) at the first measurement, the pose plus
    ``first_noise`` (noise row 0), and r_v at 1.
    """
    i = spec.initial
    if spec.observer.kind == "finite-difference":
        n = np.asarray(first_noise, dtype=np.float64)
        state = np.array([i.x, i.y, i.theta, i.v, i.omega, i.x, i.y, i.theta, 1.0])
        state[5:8] += n
        return state
    r_v = i.r_v if spec.observer.dynamic_scaling else 1.0
    return np.array([i.x, i.y, i.theta, i.v, i.omega, i.v_I, i.omega_I, i.theta_hat, r_v])
