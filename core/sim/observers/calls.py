"""The calls of the kernel and the offline integrator into the spec's observer.

Each function here takes the observer's parameters ``p`` first and calls the function of
that name which the observer of ``p``'s class declares (:mod:`.base`). Compiled, the choice
is made when the caller is compiled (:func:`~..numba_jit.by_type`): numba specialises the kernel
per observer, so there is no dispatch per step. In Python (the tests' plain build) the same
choice is made per call.
"""

from __future__ import annotations

import numpy as np

from ..numba_jit import by_type, jit
from . import by_params


@jit
def _no_update(p, o, m):
    return o, True


@jit
def _no_measure(p, o, kind, z):
    return o, True


@jit
def _no_transition(p, o, h):
    return np.eye(5)


@jit
def _no_filter_state(p, o):
    return (0.0,) * 20


@jit
def _true(p):
    return True


@jit
def _false(p):
    return False


def _compiled(params: type, name: str):
    """The compiled function ``name`` of the observer whose parameters are ``params``."""
    observer = by_params(params)
    if name == "is_filter":
        return _true if observer.is_filter else _false
    if name == "update" and not observer.is_filter:
        return _no_update
    if name == "measure" and observer.measure is None:
        return _no_measure
    if name == "transition" and observer.transition is None:
        return _no_transition
    if name == "filter_state" and observer.filter_state is None:
        return _no_filter_state
    return getattr(observer, name)


@by_type(_compiled)
def prepare(p, o):
    """What a stage shares between the observer's functions (cos θ̂, sin θ̂, …)."""
    return by_params(type(p)).prepare(p, o)


@by_type(_compiled)
def estimate(p, o, aux, m):
    """v̂, ω̂ from the observer's state and the measurement m = (x_m, y_m, θ_m, cos θ_m,
    sin θ_m)."""
    return by_params(type(p)).estimate(p, o, aux, m)


@by_type(_compiled)
def rates(p, o, aux, m, v_hat, w_hat, tv_hat, tw_hat, u1, u2):
    """The rates of the observer's states."""
    return by_params(type(p)).rates(p, o, aux, m, v_hat, w_hat, tv_hat, tw_hat, u1, u2)


@by_type(_compiled)
def log(p, o, aux, m, v_hat, w_hat, truth, row):
    """The observer's fields and estimated pose into the log row."""
    by_params(type(p)).log(p, o, aux, m, v_hat, w_hat, truth, row)


@by_type(_compiled)
def is_filter(p):
    """True for an observer that corrects its state at measurement instants."""
    return by_params(type(p)).is_filter


@by_type(_compiled)
def update(p, o, m):
    """The state corrected by the measurement m, and whether the correction succeeded (the
    state unchanged, and true, for an observer that does not correct)."""
    observer = by_params(type(p))
    # is_filter is `update is not None`, which mypy does not see through the property
    return observer.update(p, o, m) if observer.is_filter else (o, True)  # type: ignore[misc]


@by_type(_compiled)
def measure(p, o, kind, z):
    """The state after one sample z of a recording's measurement of code ``kind`` (wheel
    speeds, gyro, twist), and whether that succeeded (unchanged, and true, for an observer
    that takes none)."""
    observer = by_params(type(p))
    return observer.measure(p, o, kind, z) if observer.measure is not None else (o, True)


@by_type(_compiled)
def transition(p, o, h):
    """A filter's transition Jacobian of its mean over h [s] from its state o, to fourth
    order (:func:`~..smoothing.transition_step`); I for an observer that is no filter."""
    observer = by_params(type(p))
    return observer.transition(p, o, h) if observer.transition is not None else np.eye(5)


@by_type(_compiled)
def filter_state(p, o):
    """A filter's x̂ and P's upper triangle (its state less the tail); zeros for an
    observer that is no filter."""
    observer = by_params(type(p))
    return observer.filter_state(p, o) if observer.filter_state is not None else (0.0,) * 20
