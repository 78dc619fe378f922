"""The spec's numbers packed into one float64 vector ``p`` for the kernel.

The kernel reads ``p[MASS]``, ``p[A3]``, ...; numba treats these module constants as
compile-time integers, so naming costs nothing. Friction is stored twice: the plant's
(``FV1`` ...) and the observer's belief (``OFV1`` ...), which the controller's friction
compensation also uses (DESIGN notes in the README).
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
N_PARAMS = 36

# Values of p[CTRL_KIND].
POSITION_FEEDBACK, OUTPUT_FEEDBACK, STATE_FEEDBACK = 0.0, 1.0, 2.0
_KINDS = {
    "position-feedback": POSITION_FEEDBACK,
    "output-feedback": OUTPUT_FEEDBACK,
    "state-feedback": STATE_FEEDBACK,
}

# State vector order (nine states, DESIGN §1).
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
    """s(0); with ``dynamic_scaling: false`` r_v is held at 1 from the start."""
    i = spec.initial
    r_v = i.r_v if spec.observer.dynamic_scaling else 1.0
    return np.array([i.x, i.y, i.theta, i.v, i.omega, i.v_I, i.omega_I, i.theta_hat, r_v])
