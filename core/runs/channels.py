"""Which channels a run writes, and which of its signals its summary covers: one owner for a
simulated run, a Monte Carlo's kept runs and an estimate over a recording (docs/mcap.md).

A run writes every channel of the contract (``signals.CHANNELS``), ``/regulation/error``
only when its controller has a target, a sensor's channel only when the spec has the sensor
(at the sensor's samples), each without the fields its observer does not fill
(its declaration's ``absent``). An estimate has no simulated plant: it writes the
measurement (without noise fields: a recording's noise is not known; none without a
pose), the estimate and the control (none without torques), and, with a truth,
``/robot/state`` and ``/observer/error`` at the ticks the truth
covers.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..signals import (
    CHANNELS,
    ERROR_SIGNALS,
    REGULATION_SIGNALS,
    SENSOR_TOPICS,
    SMOOTHED_TOPIC,
    TARGET_TOPICS,
    channel_fields,
)
from ..sim.observers import observer_of
from ..spec.model import Spec

Fields = tuple[tuple[str, str], ...]  # (field, column) pairs

NOISE_FIELDS = frozenset({"noise_x", "noise_y", "noise_theta"})
ESTIMATE_TOPICS = ("/robot/measurement", "/observer/estimate", "/control")
TRUTH_TOPICS = ("/robot/state", "/observer/error")


@dataclass(frozen=True)
class Layout:
    """The contract channels of one output file, their fields, and the topics written only
    at the ticks a recording's truth covers."""

    channels: tuple[tuple[str, Fields], ...]
    covered_only: frozenset[str] = frozenset()
    # topic -> (period, first): written at ticks first, first + period, … only (a sensor's)
    periodic: tuple[tuple[str, int, int], ...] = ()
    # from rows of their own, beside the others' (an estimate's smoothed estimate)
    own_rows: frozenset[str] = frozenset()

    @property
    def topics(self) -> list[str]:
        return [topic for topic, _ in self.channels]


def has_target(spec: Spec) -> bool:
    """The controller regulates to a target (output- and state-feedback; not the position
    feedback nor the open-loop excitation)."""
    return hasattr(spec.controller, "target")


def run_layout(spec: Spec) -> Layout:
    """The channels a simulated run of ``spec`` writes: a sensor's at its own samples (the
    wheel speeds from the second, the first difference of the counts)."""
    absent = observer_of(spec).absent
    periodic = []
    for topic, name in SENSOR_TOPICS.items():
        sensor = getattr(spec.sensors, name)
        if sensor is not None:
            period = round(spec.log.rate_hz / sensor.rate_hz)
            periodic.append((topic, period, period if topic == "/sensors/wheels" else 0))
    written = {t for t, _, _ in periodic}
    topics = [t for t in CHANNELS if (has_target(spec) or t not in TARGET_TOPICS)
              and (t not in SENSOR_TOPICS or t in written) and t != SMOOTHED_TOPIC]  # fmt: skip
    return Layout(tuple((t, channel_fields(t, absent)) for t in topics), periodic=tuple(periodic))


def estimate_layout(
    spec: Spec,
    has_truth: bool,
    has_pose: bool = True,
    has_torques: bool = True,
    smoothed: bool = False,
    smoothed_errors: bool = False,
) -> Layout:
    """The channels an estimate with ``spec``'s observer writes over a recording (without
    the measurement or the control where it read no pose or no torques), and with
    ``smoothed`` the smoother's (its errors with ``smoothed_errors``: a truth at every
    tick)."""
    absent = observer_of(spec).absent
    left_out = {"/robot/measurement": not has_pose, "/control": not has_torques}
    channels = [(t, channel_fields(t, absent | NOISE_FIELDS)) for t in ESTIMATE_TOPICS
                if not left_out.get(t)]  # fmt: skip
    if has_truth:
        channels += [(t, channel_fields(t, absent)) for t in TRUTH_TOPICS]
    if smoothed:
        errors = frozenset() if smoothed_errors else frozenset({"v_bar", "omega_bar"})
        channels.append((SMOOTHED_TOPIC, channel_fields(SMOOTHED_TOPIC, errors)))
    return Layout(
        tuple(channels),
        frozenset(TRUTH_TOPICS) if has_truth else frozenset(),
        own_rows=frozenset({SMOOTHED_TOPIC}) if smoothed else frozenset(),
    )


def topics_of(spec: Spec) -> list[str]:
    """The contract channels a run of ``spec`` writes."""
    return run_layout(spec).topics


def file_topics(spec: Spec) -> list[str]:
    """Every channel a run of ``spec`` writes, as ``diffobs info`` lists them: the contract's
    signal channels and Foxglove's."""
    from ..record.foxglove import foxglove_channels

    return topics_of(spec) + [c.topic for c in foxglove_channels(has_target(spec))]


def summary_signals(layout: Layout | Spec) -> tuple[str, ...]:
    """The error signals whose metrics a file of ``layout`` (or a run of a spec) summarises:
    the observer's errors and the regulation errors, those of its channels."""
    if isinstance(layout, Spec):
        layout = run_layout(layout)
    channels = dict(layout.channels)
    logged = {field for field, _ in channels.get("/observer/error", ())}
    regulation = REGULATION_SIGNALS if "/regulation/error" in channels else ()
    return tuple(s for s in ERROR_SIGNALS if s in logged) + regulation


ESTIMATE_STATISTICS = ("nis",)  # of /observer/estimate: a Monte Carlo reduces them too


def mc_signals(spec: Spec) -> tuple[str, ...]:
    """The signals a Monte Carlo of ``spec`` reduces to statistics per tick: the summary's
    error signals, then a filter's NIS (whose mean over the runs is judged against its χ²
    band, as the NEES's is)."""
    layout = run_layout(spec)
    estimate = {field for field, _ in dict(layout.channels).get("/observer/estimate", ())}
    return summary_signals(layout) + tuple(s for s in ESTIMATE_STATISTICS if s in estimate)
