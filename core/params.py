"""The spec's numbers packed into one float64 vector ``p`` for the kernel.

The kernel reads ``p[MASS]``, ``p[A3]``, ...; numba treats these module constants as
compile-time integers, so naming costs nothing. Friction is stored twice: the plant's
(``FV1`` ...) and the observer's belief (``OFV1`` ...), which the controller's friction
compensation also uses (DESIGN notes in the README).

``observer.kind: finite-difference`` (the baseline without an observer) reuses three of the
observer's state slots for its low-pass filter states, so the state stays nine long:
v_I holds q_x, ω_I holds q_y, θ̂ holds q_θ, and r_v is held at 1.
"""

from __future__ import annotations

import numpy as np

from .spec_model import Spec

# Robot and plant friction (paper section II).
MASS, INERTIA, WHEEL_R, HALF_AXLE = 0, 1, 2, 3
FV1, FV2, ALPHA1, FW1, FW2, ALPHA2 = 4, 5, 6, 7, 8, 9
# Observer (Proposition 1) and its own friction belief; COULOMB and SCALING are 0/1 switches.
A1, A3, LAMBDA5, COULOMB, SCALING = 10, 11, 12, 13, 14
OFV1, OFV2, OALPHA1, OFW1, OFW2, OALPHA2 = 15, 16, 17, 18, 19, 20
# Controller: KIND selects the law; the rest are its gains.
CTRL_KIND, KX, KC = 21, 22, 23
XD, YD, THD = 24, 25, 26
PV, DV, PW, DW, KI = 27, 28, 29, 30, 31
EXC_A, EXC_W, EXC_PHI, FRIC_COMP = 32, 33, 34, 35
# Observer kind, and the finite-difference baseline's cut-off ω_c = 2π·cutoff_hz [rad/s].
OBS_KIND, W_C = 36, 37
N_PARAMS = 38

# Values of p[CTRL_KIND].
POSITION_FEEDBACK, OUTPUT_FEEDBACK, STATE_FEEDBACK = 0.0, 1.0, 2.0
_KINDS = {
    "position-feedback": POSITION_FEEDBACK,
    "output-feedback": OUTPUT_FEEDBACK,
    "state-feedback": STATE_FEEDBACK,
}

# Values of p[OBS_KIND].
IMMERSION_INVARIANCE, FINITE_DIFFERENCE = 0.0, 1.0
_OBSERVERS = {"immersion-invariance": IMMERSION_INVARIANCE, "finite-difference": FINITE_DIFFERENCE}

# State vector order (nine states, DESIGN §1). For finite-difference VI, WI, THH hold the
# filter states q_x, q_y, q_θ (module docstring).
X, Y, TH, V, W, VI, WI, THH, RV = range(9)
N_STATE = 9


def pack_params(spec: Spec) -> np.ndarray:
    """The parameter vector of ``spec``."""
    p = np.zeros(N_PARAMS)
    r, f, o, b = spec.robot, spec.friction, spec.observer, spec.observer_friction
    p[[MASS, INERTIA, WHEEL_R, HALF_AXLE]] = r.mass, r.inertia, r.wheel_radius, r.half_axle
    p[[FV1, FV2, ALPHA1, FW1, FW2, ALPHA2]] = f.fv1, f.fv2, f.alpha1, f.fw1, f.fw2, f.alpha2
    p[[A1, A3, LAMBDA5, COULOMB, SCALING]] = o.a1, o.a3, o.lambda5, o.coulomb, o.dynamic_scaling
    p[[OFV1, OFV2, OALPHA1, OFW1, OFW2, OALPHA2]] = b.fv1, b.fv2, b.alpha1, b.fw1, b.fw2, b.alpha2
    p[OBS_KIND] = _OBSERVERS[o.kind]
    if o.kind == "finite-difference":
        p[W_C] = 2.0 * np.pi * o.cutoff_hz
    c = spec.controller
    p[CTRL_KIND] = _KINDS[c.kind]
    if c.kind == "position-feedback":
        p[[KX, KC]] = c.kx, c.kc
    else:
        g, e = c.gains, c.excitation
        p[[XD, YD, THD]] = c.target.x, c.target.y, c.target.theta
        p[[PV, DV, PW, DW, KI]] = g.p_v, g.d_v, g.p_omega, g.d_omega, g.K_I
        p[[EXC_A, EXC_W, EXC_PHI, FRIC_COMP]] = (
            e.amplitude,
            e.omega,
            e.phase,
            c.friction_compensation,
        )
    return p


def initial_state(spec: Spec) -> np.ndarray:
    """s(0); with ``dynamic_scaling: false`` r_v is held at 1 from the start.

    finite-difference starts its filter at the first measurement, q(0) = (z_m(0), θ_m(0)),
    so the derivative estimate starts at 0. The spec has no noise draws, so q is set to the
    true pose here and :class:`~diffobs.core.simulate.Simulation` adds noise row 0.
    """
    i = spec.initial
    if spec.observer.kind == "finite-difference":
        return np.array([i.x, i.y, i.theta, i.v, i.omega, i.x, i.y, i.theta, 1.0])
    r_v = i.r_v if spec.observer.dynamic_scaling else 1.0
    return np.array([i.x, i.y, i.theta, i.v, i.omega, i.v_I, i.omega_I, i.theta_hat, r_v])
