"""What a recording gives a caller that uses some kinds of signal: the topics chosen for them
and their series, read once. ``estimate`` (:func:`~.estimate.plan_estimate`) and
``identify`` (:func:`diffobs.core.identify.plan.plan_identify`) both start here; what each
does with the series (an observer's noise and the file's digest; a fit) is its own."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from ..sim.observers.measurements import WHAT
from .feeds import choose_topics
from .recording import Recording, open_recording
from .sensors import gyro_series, twist_series, wheel_speed_series
from .series import Series
from .sources import effort_series, pose_series, truth_series, understood


@dataclass(frozen=True)
class Sources:
    """What to read from the recording; None means the default (:mod:`.feeds`)."""

    pose: str | None = None
    effort: str | None = None
    truth: str | None = None  # "none": no truth even where the default has one
    joints: tuple[str, str] | None = None
    time: str = "header"  # header | log
    wheel_speeds: str | None = None
    gyro: str | None = None
    twist: str | None = None

    def given(self) -> dict[str, str | None]:
        """The topics given, by the kind of signal (:data:`~.feeds.FLAGS`)."""
        return {"pose": self.pose, "torques": self.effort, "wheel_speeds": self.wheel_speeds,
                "gyro": self.gyro, "twist": self.twist}  # fmt: skip


@dataclass
class Recorded:
    """The series of a recording for the kinds a caller uses, the recording still open."""

    rec: Recording
    topics: dict[str, str]  # kind → the topic read for it (:func:`~.feeds.choose_topics`)
    pose: Series | None
    effort: Series | None
    measured: dict[str, Series]  # wheel_speeds, gyro, twist: the ones used and recorded
    truth: Series | None
    notes: list[str] = field(default_factory=list)  # each prefixed with the recording's path

    @property
    def path(self) -> Path:
        return self.rec.path

    def warnings(self) -> list[str]:
        """The reader's warnings, each series' gaps and a cut file's end, each prefixed with
        the recording's path."""
        read = [s for s in (self.pose, self.effort, *self.measured.values()) if s is not None]
        out = [f"{self.path}: {w}" for w in self.rec.warnings]
        out += [f"{self.path}: {gap}" for series in read for gap in series.gaps()]
        if self.rec.truncated:
            out.append(f"{self.path}: {self.rec.truncated}")
        return out


@contextmanager
def read_recording(
    recording: str | Path, sources: Sources, used: frozenset[str], observer_kind: str
) -> Iterator[Recorded]:
    """Open ``recording``, choose a topic for each kind in ``used`` (or given in
    ``sources``) and read their series; a topic given for a kind not used is noted and not
    read. The recording closes when the ``with`` ends (bad input: exit 2)."""
    notes: list[str] = []
    with open_recording(recording, understood) as rec:
        topics = choose_topics(rec, sources.given(), used, observer_kind)
        truth_name = _truth_topic(rec, sources)
        for kind, name in sources.given().items():
            if name and kind not in used and kind != "pose":
                notes.append(f"{name}: {observer_kind} does not use {WHAT[kind]}; not read")
                topics.pop(kind, None)
        named = [(topics[k].partition(":")[0], k.replace("_", " ")) for k in topics]
        rec.load([rec.topic(name, what) for name, what in named + [(truth_name, "truth")]
                  if name])  # fmt: skip
        time = sources.time
        pose = pose_series(rec, topics["pose"], time) if "pose" in topics else None
        effort = (effort_series(rec, topics["torques"], sources.joints, time)
                  if "torques" in topics else None)  # fmt: skip
        measured = {}
        if "wheel_speeds" in topics:
            measured["wheel_speeds"] = wheel_speed_series(
                rec, topics["wheel_speeds"], sources.joints, time, notes
            )
        if "gyro" in topics:
            measured["gyro"] = gyro_series(rec, topics["gyro"], time)
        if "twist" in topics:
            measured["twist"] = twist_series(rec, topics["twist"], time)
        truth = truth_series(rec, truth_name, time) if truth_name else None
        notes = [f"{rec.path}: {n}" for n in rec.notes + notes]
        yield Recorded(rec, topics, pose, effort, measured, truth, notes)


def _truth_topic(rec: Recording, sources: Sources) -> str | None:
    """The truth to compare with: the one given, else a diffobs run's /robot/state."""
    if sources.truth == "none":
        return None
    if sources.truth:
        return sources.truth
    if rec.is_diffobs_run and "/robot/state" in rec.topics:
        return "/robot/state"
    return None
