"""The spec's numbers as the kernel reads them: the plant's and the controller's in one named
tuple of scalars, :class:`Model`, and the observer's in a tuple of its own
(``core/sim/observers/``).

The tuples are passed to the compiled kernel whole; numba keeps them in registers, so naming
a parameter (``q.kx``) costs nothing. One entry is not a scalar: ``lines``, the
``excitation`` controller's multisine lines (:mod:`.multisine`), a C-contiguous float64
array of rows [2π·f, amplitude, phase], u1's ``n_u1`` first; every other controller has the
empty (0, 3) array, so the kernel is typed alike for all (one compiled kernel per observer,
as before). The friction belief ``ofv1`` … is the observer's
(``spec.observer_friction``), which the controllers' friction compensation uses
(docs/design.md §Decisions).

State order (docs/design.md §State): the plant's x, y, θ, v, ω, then the observer's own
states in the order its declaration gives.
"""

from __future__ import annotations

from collections import namedtuple
from typing import TYPE_CHECKING

import numpy as np

from . import multisine
from .observers import observer_of

if TYPE_CHECKING:
    from ..spec.model import Spec

X, Y, TH, V, W = range(5)
N_PLANT = 5

# Values of Model.ctrl_kind.
POSITION_FEEDBACK, OUTPUT_FEEDBACK, STATE_FEEDBACK, EXCITATION = 0, 1, 2, 3
_CONTROLLERS = {
    "position-feedback": POSITION_FEEDBACK,
    "output-feedback": OUTPUT_FEEDBACK,
    "state-feedback": STATE_FEEDBACK,
    "excitation": EXCITATION,
}

# tanh_u: the controller's friction compensation needs tanh(α̂1·v̂), tanh(α̂2·ω̂)
# (output-feedback); tanh_rhs: a stage needs them (tanh_u, or the observer's model).
Model = namedtuple(
    "Model",
    (
        "mass", "inertia", "wheel_r", "half_axle",  # robot
        "fv1", "fv2", "alpha1", "fw1", "fw2", "alpha2",  # plant friction
        "ofv1", "ofv2", "oalpha1", "ofw1", "ofw2", "oalpha2",  # observer's friction belief
        "ctrl_kind", "kx", "kc", "x_d", "y_d", "theta_d",  # controller
        "p_v", "d_v", "p_w", "d_w", "k_i", "exc_a", "exc_w", "exc_phi", "fric_comp",
        "tanh_u", "tanh_rhs",
        "lines", "n_u1",  # excitation: the multisine's lines, u1's first
    ),
)  # fmt: skip


def model_of(spec: Spec) -> Model:
    """The :class:`Model` of ``spec``: floats for numbers, bools for switches, an int kind."""
    r, f, b, c = spec.robot, spec.friction, spec.observer_friction, spec.controller
    lines, n_u1 = multisine.NO_LINES, 0
    if c.kind in ("position-feedback", "excitation"):
        kx, kc = (c.kx, c.kc) if c.kind == "position-feedback" else (0.0, 0.0)
        target = (0.0,) * 3
        gains = (0.0,) * 5
        excitation = (0.0,) * 3
        fric_comp = False
        if c.kind == "excitation":
            (lo, hi), rms = c.band_hz, c.rms
            lines = multisine.lines(lo, hi, rms.u1, rms.u2, spec.seed)
            n_u1 = len(multisine.harmonics(lo, hi)[0])
    else:
        kx = kc = 0.0
        g, e = c.gains, c.excitation
        target = (c.target.x, c.target.y, c.target.theta)
        gains = (g.p_v, g.d_v, g.p_omega, g.d_omega, g.K_I)
        excitation = (e.amplitude, e.omega, e.phase)
        fric_comp = bool(c.friction_compensation)
    kind = _CONTROLLERS[c.kind]
    tanh_u = fric_comp and kind == OUTPUT_FEEDBACK
    numbers = [r.mass, r.inertia, r.wheel_radius, r.half_axle]
    numbers += [f.fv1, f.fv2, f.alpha1, f.fw1, f.fw2, f.alpha2]
    numbers += [b.fv1, b.fv2, b.alpha1, b.fw1, b.fw2, b.alpha2]
    return Model(  # type: ignore[call-arg]  # mypy does not count starred arguments
        *map(float, numbers),
        kind, float(kx), float(kc), *map(float, target),
        *map(float, gains), *map(float, excitation), fric_comp,
        tanh_u, tanh_u or observer_of(spec).uses_hat_tanh(spec), lines, n_u1,
    )  # fmt: skip


def plant_initial(spec: Spec) -> tuple[float, float, float, float, float]:
    """The plant's x, y, θ, v, ω at t = 0."""
    i = spec.initial
    return (float(i.x), float(i.y), float(i.theta), float(i.v), float(i.omega))


def initial_state(spec: Spec, noise0: np.ndarray) -> tuple[float, ...]:
    """s(0): the plant's, then the observer's from the spec and the first measurement, the
    initial pose plus the noise row ``noise0`` of t = 0."""
    plant = plant_initial(spec)
    first = (float(plant[0] + noise0[0]), float(plant[1] + noise0[1]), float(plant[2] + noise0[2]))
    return plant + tuple(observer_of(spec).start(spec, first))
