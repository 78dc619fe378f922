"""The logged signals: one row per log tick, and which columns make each MCAP channel.

The kernel fills rows in ``COLUMNS`` order (``sim.kernel.write_row``, by ``ROW``); the
writer slices them into the channels of the MCAP contract (docs/mcap.md). Fields carry the
contract's names; the measured position is stored in columns ``x_m``, ``y_m``, ``theta_m``
and published as ``x``, ``y``, ``theta`` on ``/robot/measurement``. Some columns are no
field of a channel: ``x_est``, ``y_est``, ``theta_est``, the estimated pose that the 3D view
draws as ``base_link_est`` (the measured pose unless the observer has its own); the
``innovation_*`` and ``corrections`` columns, a filter's latest correction, which the
innovation tests read (:mod:`diffobs.core.runs.innovations`).

An observer may declare fields of its own (docs/design.md §Declared fields): registering it
appends their columns after these and their fields to its channels (:func:`declare_fields`),
so the row's width is :func:`n_columns`, asked when rows are allocated.
"""

from __future__ import annotations

import re
from collections import namedtuple
from collections.abc import Mapping
from typing import Any

COLUMNS: tuple[str, ...] = (
    "t",
    "x", "y", "theta", "v", "omega",
    "x_m", "y_m", "theta_m", "noise_x", "noise_y", "noise_theta",
    "v_hat", "omega_hat", "theta_hat", "r_v", "v_I", "omega_I",
    "v_bar", "omega_bar", "theta_bar", "r_v_bar", "z_v", "H_z",
    "u1", "u2", "tau1", "tau2",
    "x_err", "y_err", "theta_err",
    "x_hat", "y_hat", "sigma_v", "sigma_omega", "nis", "nees",
    "x_est", "y_est", "theta_est",
    "phi_r", "phi_l", "phi_dot_r", "phi_dot_l", "gyro_omega",
    "innovation_kind", "corrections", "innovation_0", "innovation_1", "innovation_2",
    "innovation_nis", "innovation_log_det",
)  # fmt: skip
N_COLUMNS = len(COLUMNS)  # the row's width; grows by the fields observers declare
COL = {name: i for i, name in enumerate(COLUMNS)}
# The column of each signal by name, as a constant the compiled kernel reads: ``out[i, ROW.v_bar]``.
# Any to a type checker, which cannot see the names of a namedtuple made from a list.
ROW: Any = namedtuple("Columns", COLUMNS)(*range(N_COLUMNS))

# topic -> ((field, column), ...) in the contract's field order (docs/mcap.md).
CHANNELS: dict[str, tuple[tuple[str, str], ...]] = {
    "/robot/state": tuple((f, f) for f in ("t", "x", "y", "theta", "v", "omega")),
    "/robot/measurement": (
        ("t", "t"), ("x", "x_m"), ("y", "y_m"), ("theta", "theta_m"),
        ("noise_x", "noise_x"), ("noise_y", "noise_y"), ("noise_theta", "noise_theta"),
    ),
    "/observer/estimate": tuple(
        (f, f)
        for f in (
            "t", "v_hat", "omega_hat", "theta_hat", "r_v", "v_I", "omega_I",
            "x_hat", "y_hat", "sigma_v", "sigma_omega", "nis",
        )
    ),
    "/observer/error": tuple(
        (f, f) for f in ("t", "v_bar", "omega_bar", "theta_bar", "r_v_bar", "z_v", "H_z", "nees")
    ),
    "/control": tuple((f, f) for f in ("t", "u1", "u2", "tau1", "tau2")),
    "/regulation/error": tuple((f, f) for f in ("t", "x_err", "y_err", "theta_err")),
    "/sensors/wheels": tuple((f, f) for f in ("t", "phi_r", "phi_l", "phi_dot_r", "phi_dot_l")),
    "/sensors/gyro": (("t", "t"), ("omega", "gyro_omega")),
    "/observer/smoothed": tuple(
        (f, f)
        for f in (
            "t", "v_hat", "omega_hat", "x_hat", "y_hat", "theta_hat", "sigma_v", "sigma_omega",
            "v_bar", "omega_bar",
        )
    ),
}  # fmt: skip
# Only in an estimate with --smooth, written after the forward pass (docs/mcap.md).
SMOOTHED_TOPIC = "/observer/smoothed"
TARGET_TOPICS = ("/regulation/error",)  # only for runs whose controller has a target
# Only for runs with the sensor (spec.sensors), each at its own rate (docs/mcap.md).
SENSOR_TOPICS = {"/sensors/wheels": "wheel_encoders", "/sensors/gyro": "gyro"}

UNITS = {
    "t": "s", "x": "m", "y": "m", "theta": "rad", "v": "m/s", "omega": "rad/s",
    "noise_x": "m", "noise_y": "m", "noise_theta": "rad",
    "v_hat": "m/s", "omega_hat": "rad/s", "theta_hat": "rad", "r_v": "1", "v_I": "m/s",
    "omega_I": "rad/s", "v_bar": "m/s", "omega_bar": "rad/s", "theta_bar": "rad",
    "r_v_bar": "1", "z_v": "m/s", "H_z": "1", "u1": "m/s²", "u2": "rad/s²",
    "tau1": "N·m", "tau2": "N·m", "x_err": "m", "y_err": "m", "theta_err": "rad",
    "x_hat": "m", "y_hat": "m", "sigma_v": "m/s", "sigma_omega": "rad/s", "nis": "1",
    "nees": "1", "phi_r": "rad", "phi_l": "rad", "phi_dot_r": "rad/s", "phi_dot_l": "rad/s",
}  # fmt: skip

# What every observer logs: the estimate v̂, ω̂ and its errors. Each observer declares which
# of the other fields of the /observer/ channels it fills (core/sim/observers/base.py).
COMMON_ESTIMATE_FIELDS = frozenset({"t", "v_hat", "omega_hat", "v_bar", "omega_bar"})


def channel_fields(topic: str, absent: frozenset[str] = frozenset()) -> tuple[tuple[str, str], ...]:
    """The (field, column) pairs ``topic`` carries, less the ``absent`` fields."""
    return tuple((f, c) for f, c in CHANNELS[topic] if f not in absent)


# The topics whose fields an observer may add to (docs/design.md §Declared fields).
DECLARABLE_TOPICS = ("/observer/estimate", "/observer/error")
_CONTRACT = (COLUMNS, dict(CHANNELS), dict(UNITS))  # the row and channels no observer added to
_FIELD_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


def declare_fields(declared: Mapping[str, tuple[str, str]]) -> None:
    """The row and channels with the fields observers declare, ``name → (topic, unit)`` in
    the order declared: each a column after the contract's (:data:`COL` gives it; the
    contract's columns keep theirs) and a field at the end of its topic's channel, with its
    unit. Replaces what an earlier call declared (the registry calls this with every
    registered observer's fields at each registration)."""
    global COLUMNS, N_COLUMNS
    columns, channels, units = _CONTRACT
    for name, (topic, unit) in declared.items():
        if name in columns:
            raise ValueError(f"field {name!r} is a contract column already; declare a new name")
        if not _FIELD_NAME.match(name):
            raise ValueError(f"field {name!r}: a lowercase name of letters, digits and _")
        if topic not in DECLARABLE_TOPICS:
            raise ValueError(f"field {name!r}: its topic is one of {list(DECLARABLE_TOPICS)}")
        if not isinstance(unit, str) or not unit:
            raise ValueError(f"field {name!r}: its unit is a non-empty string ('1': none)")
    COLUMNS = (*columns, *declared)
    N_COLUMNS = len(COLUMNS)
    COL.clear()
    COL.update({name: i for i, name in enumerate(COLUMNS)})
    for topic, fields in channels.items():
        added = tuple((name, name) for name, (t, _) in declared.items() if t == topic)
        CHANNELS[topic] = fields + added
    UNITS.clear()
    UNITS.update(units)
    UNITS.update({name: unit for name, (_, unit) in declared.items()})


def n_columns() -> int:
    """The log row's width: the contract's columns and those declared since."""
    return N_COLUMNS


# The error signals whose final / peak / RMS go into diffobs.summary.
ERROR_SIGNALS = ("v_bar", "omega_bar", "theta_bar", "r_v_bar", "z_v", "H_z", "nees")
REGULATION_SIGNALS = ("x_err", "y_err", "theta_err")
