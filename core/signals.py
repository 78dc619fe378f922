"""The logged signals: one row per log tick, and which columns make each MCAP channel.

The kernel fills rows in ``COLUMNS`` order (``sim.kernel.write_row``, by ``ROW``); the
writer slices them into the channels of the MCAP contract (docs/mcap.md). Fields carry the
contract's names; the measured position is stored in columns ``x_m``, ``y_m``, ``theta_m``
and published as ``x``, ``y``, ``theta`` on ``/robot/measurement``.
"""

from __future__ import annotations

from collections import namedtuple

COLUMNS: tuple[str, ...] = (
    "t",
    "x", "y", "theta", "v", "omega",
    "x_m", "y_m", "theta_m", "noise_x", "noise_y", "noise_theta",
    "v_hat", "omega_hat", "theta_hat", "r_v", "v_I", "omega_I",
    "v_bar", "omega_bar", "theta_bar", "r_v_bar", "z_v", "H_z",
    "u1", "u2", "tau1", "tau2",
    "x_err", "y_err", "theta_err",
)  # fmt: skip
N_COLUMNS = len(COLUMNS)
COL = {name: i for i, name in enumerate(COLUMNS)}
# The column of each signal by name, as a constant the compiled kernel reads: ``out[i, ROW.v_bar]``.
ROW = namedtuple("Columns", COLUMNS)(*range(N_COLUMNS))

# topic -> ((field, column), ...) in the contract's field order (docs/mcap.md).
CHANNELS: dict[str, tuple[tuple[str, str], ...]] = {
    "/robot/state": tuple((f, f) for f in ("t", "x", "y", "theta", "v", "omega")),
    "/robot/measurement": (
        ("t", "t"), ("x", "x_m"), ("y", "y_m"), ("theta", "theta_m"),
        ("noise_x", "noise_x"), ("noise_y", "noise_y"), ("noise_theta", "noise_theta"),
    ),
    "/observer/estimate": tuple(
        (f, f) for f in ("t", "v_hat", "omega_hat", "theta_hat", "r_v", "v_I", "omega_I")
    ),
    "/observer/error": tuple(
        (f, f) for f in ("t", "v_bar", "omega_bar", "theta_bar", "r_v_bar", "z_v", "H_z")
    ),
    "/control": tuple((f, f) for f in ("t", "u1", "u2", "tau1", "tau2")),
    "/regulation/error": tuple((f, f) for f in ("t", "x_err", "y_err", "theta_err")),
}  # fmt: skip
TARGET_TOPICS = ("/regulation/error",)  # only for runs whose controller has a target

UNITS = {
    "t": "s", "x": "m", "y": "m", "theta": "rad", "v": "m/s", "omega": "rad/s",
    "noise_x": "m", "noise_y": "m", "noise_theta": "rad",
    "v_hat": "m/s", "omega_hat": "rad/s", "theta_hat": "rad", "r_v": "1", "v_I": "m/s",
    "omega_I": "rad/s", "v_bar": "m/s", "omega_bar": "rad/s", "theta_bar": "rad",
    "r_v_bar": "1", "z_v": "m/s", "H_z": "1", "u1": "m/s²", "u2": "rad/s²",
    "tau1": "N·m", "tau2": "N·m", "x_err": "m", "y_err": "m", "theta_err": "rad",
}  # fmt: skip

# Fields an observer cannot fill, by ``observer.kind``: logged absent, never as NaN. The
# finite-difference baseline has no θ̂, r_v or integral states (its filter sits in their slots).
ABSENT_FIELDS: dict[str, frozenset[str]] = {
    "finite-difference": frozenset(
        {"theta_hat", "r_v", "v_I", "omega_I", "theta_bar", "r_v_bar", "z_v", "H_z"}
    )
}


def absent_fields(observer_kind: str) -> frozenset[str]:
    """The fields a run with this observer does not log."""
    return ABSENT_FIELDS.get(observer_kind, frozenset())


def channel_fields(topic: str, observer_kind: str) -> tuple[tuple[str, str], ...]:
    """The (field, column) pairs ``topic`` carries for a run with this observer."""
    absent = absent_fields(observer_kind)
    return tuple((f, c) for f, c in CHANNELS[topic] if f not in absent)


# The error signals whose final / peak / RMS go into diffobs.summary.
ERROR_SIGNALS = ("v_bar", "omega_bar", "theta_bar", "r_v_bar", "z_v", "H_z")
REGULATION_SIGNALS = ("x_err", "y_err", "theta_err")
