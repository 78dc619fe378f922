"""The spec's numbers as the kernel reads them: one named tuple of scalars, :class:`Model`.

The tuple is passed to the compiled kernel whole; numba keeps it in registers, so naming a
parameter (``q.a3``) costs nothing. Friction appears twice: the plant's (``fv1`` …) and
the observer's belief (``ofv1`` …), which the controllers' friction compensation also uses
(docs/design.md §Decisions).

State vector order (nine states, docs/design.md §State): x, y, θ, v, ω, v_I, ω_I, θ̂, r_v.
``observer.kind: finite-difference`` keeps the state nine long: its low-pass states q_x,
q_y, q_θ sit in the v_I, ω_I, θ̂ slots and r_v is held at 1.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from ..spec.model import Spec

X, Y, TH, V, W, VI, WI, THH, RV = range(9)
N_STATE = 9

# Values of Model.ctrl_kind.
POSITION_FEEDBACK, OUTPUT_FEEDBACK, STATE_FEEDBACK = 0, 1, 2
_CONTROLLERS = {
    "position-feedback": POSITION_FEEDBACK,
    "output-feedback": OUTPUT_FEEDBACK,
    "state-feedback": STATE_FEEDBACK,
}

# tanh_u: the controller's friction compensation needs tanh(α̂1·v̂), tanh(α̂2·ω̂)
# (output-feedback); tanh_rhs: a stage needs them (tanh_u, or the observer's Coulomb terms).
Model = namedtuple(
    "Model",
    (
        "mass", "inertia", "wheel_r", "half_axle",  # robot
        "fv1", "fv2", "alpha1", "fw1", "fw2", "alpha2",  # plant friction
        "a1", "a3", "lambda5", "coulomb", "scaling",  # observer (Proposition 1)
        "ofv1", "ofv2", "oalpha1", "ofw1", "ofw2", "oalpha2",  # observer's friction belief
        "ctrl_kind", "kx", "kc", "x_d", "y_d", "theta_d",  # controller
        "p_v", "d_v", "p_w", "d_w", "k_i", "exc_a", "exc_w", "exc_phi", "fric_comp",
        "fd", "w_c",  # finite-difference baseline: on, and ω_c = 2π·cutoff_hz [rad/s]
        "tanh_u", "tanh_rhs",
    ),
)  # fmt: skip


def model_of(spec: Spec) -> Model:
    """The :class:`Model` of ``spec``: floats for numbers, bools for switches, an int kind."""
    r, f, o, b, c = (
        spec.robot,
        spec.friction,
        spec.observer,
        spec.observer_friction,
        spec.controller,
    )
    fd = o.kind == "finite-difference"
    coulomb = bool(o.coulomb)
    if c.kind == "position-feedback":
        kx, kc = c.kx, c.kc
        target = (0.0,) * 3
        gains = (0.0,) * 5
        excitation = (0.0,) * 3
        fric_comp = False
    else:
        kx = kc = 0.0
        g, e = c.gains, c.excitation
        target = (c.target.x, c.target.y, c.target.theta)
        gains = (g.p_v, g.d_v, g.p_omega, g.d_omega, g.K_I)
        excitation = (e.amplitude, e.omega, e.phase)
        fric_comp = bool(c.friction_compensation)
    kind = _CONTROLLERS[c.kind]
    tanh_u = fric_comp and kind == OUTPUT_FEEDBACK
    numbers = [
        r.mass, r.inertia, r.wheel_radius, r.half_axle,
        f.fv1, f.fv2, f.alpha1, f.fw1, f.fw2, f.alpha2,
        o.a1, o.a3, o.lambda5,
    ]  # fmt: skip
    belief = [b.fv1, b.fv2, b.alpha1, b.fw1, b.fw2, b.alpha2]
    return Model(
        *map(float, numbers), coulomb, bool(o.dynamic_scaling),
        *map(float, belief),
        kind, float(kx), float(kc), *map(float, target),
        *map(float, gains), *map(float, excitation), fric_comp,
        fd, float(2.0 * np.pi * o.cutoff_hz) if fd else 0.0,
        tanh_u, tanh_u or (coulomb and not fd),
    )  # fmt: skip


def initial_state(spec: Spec) -> np.ndarray:
    """s(0); with ``dynamic_scaling: false`` r_v is held at 1 from the start.

    finite-difference starts its filter at the first measurement, q(0) = (z_m(0), θ_m(0)),
    so the derivative estimate starts at 0. The spec has no noise draws, so q is set to the
    true pose here and :class:`~diffobs.core.sim.simulate.Simulation` adds noise row 0.
    """
    i = spec.initial
    if spec.observer.kind == "finite-difference":
        return np.array([i.x, i.y, i.theta, i.v, i.omega, i.x, i.y, i.theta, 1.0])
    r_v = i.r_v if spec.observer.dynamic_scaling else 1.0
    return np.array([i.x, i.y, i.theta, i.v, i.omega, i.v_I, i.omega_I, i.theta_hat, r_v])
