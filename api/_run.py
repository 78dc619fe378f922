"""A run: its spec, summary and signals, read from its MCAP file or simulated in memory
(docs/python.md).

One class for both, so a notebook treats them alike. ``spec`` and ``summary`` are the dicts
of the file's ``diffobs.spec`` and ``diffobs.summary`` records (a simulated run's are those
its file would hold); ``channel(topic)`` maps each field of a channel to its values over the
run's log ticks, ``t`` included, as docs/mcap.md §Channels lists them.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ._frames import import_pandas

if TYPE_CHECKING:
    import pandas

Reader = Callable[[str], Mapping[str, np.ndarray]]  # topic → field → values


class Run:
    """One run of diffobs, made by :func:`diffobs.load` (``path`` is its file) or
    :func:`diffobs.simulate` (``path`` is None): ``spec`` and ``summary`` (dicts), and the
    channels of signals named by ``topics``, each read by :meth:`channel` or
    :meth:`to_pandas`.

    ``fields`` gives each topic's fields in the file's order, ``ticks`` its number of
    messages, and ``read(topic)`` its values (read when first asked for)."""

    def __init__(
        self,
        spec: dict,
        summary: dict,
        fields: Mapping[str, Sequence[str]],
        ticks: Mapping[str, int],
        read: Reader,
        path: Path | None = None,
    ) -> None:
        self.spec = spec
        self.summary = summary
        self.path = path
        self._fields = {topic: tuple(names) for topic, names in fields.items()}
        self._ticks = dict(ticks)
        self._read = read

    @property
    def diagnostics(self) -> dict:
        """What the run's summary judges without a truth (docs/design.md §Innovation tests,
        §Pose prediction): a filter's ``nis_mean``, ``innovation_whiteness`` and
        ``log_likelihood``, every estimator's ``prediction_rms``; {} for a file without."""
        return self.summary.get("diagnostics", {})

    @property
    def topics(self) -> list[str]:
        """The channels of signals, in the file's order (Foxglove's own, such as ``/tf`` and
        ``/log``, are not among them)."""
        return list(self._fields)

    @property
    def name(self) -> str:
        """The spec's name."""
        return str(self.spec.get("name", self.path.stem if self.path else ""))

    @property
    def variant(self) -> str:
        """The variant the run is of (``base`` for a spec of one run); empty if none."""
        return str(self.summary.get("variant", ""))

    @property
    def status(self) -> str:
        """How the run ended: ``ok``, ``diverged``, ``interrupted``, or ``truncated`` for a
        file cut short."""
        return str(self.summary.get("status", "unknown"))

    def channel(self, topic: str) -> dict[str, np.ndarray]:
        """Every field of ``topic``, ``t`` [s] first, as a read-only float64 array with one
        value per log tick; the fields and units are docs/mcap.md's."""
        names = self._fields_of(topic)
        values = self._read(topic)
        if not values:  # a channel without messages (a file cut short)
            return {name: _read_only(np.empty(0)) for name in names}
        return {name: _read_only(values[name]) for name in names or values}

    def to_pandas(self, topic: str | None = None, *, time: str = "seconds") -> pandas.DataFrame:
        """``channel(topic)`` as a DataFrame indexed by ``t``, one column per other field
        (its own copy of the values); without a topic the whole run, a column per
        ``topic.field`` in the checks' naming (``observer_error.v_bar``), aligned on the log
        ticks (NaN where a channel has no message: a sensor's between its samples). ``time``
        "seconds" indexes by t [s], "timedelta" by a ``TimedeltaIndex`` (for ``resample``).
        Needs pandas: ``pip install diffobs[pandas]``."""
        pd = import_pandas("Run.to_pandas")
        if time not in ("seconds", "timedelta"):
            raise ValueError(f"time: 'seconds' or 'timedelta', not {time!r}")
        if topic is not None:
            frame = self._frame(pd, topic, lambda field: field)
        else:
            frames = [self._frame(pd, t, lambda field, t=t: f"{t[1:].replace('/', '_')}.{field}")
                      for t in self.topics]  # fmt: skip
            longest = max(frames, key=len, default=pd.DataFrame())
            frame = pd.concat([f.reindex(longest.index) for f in frames], axis=1)
        if time == "timedelta":  # whole nanoseconds: t is k·tick to the last digit
            ns = np.rint(np.asarray(frame.index, dtype=float) * 1e9).astype(np.int64)
            frame.index = pd.to_timedelta(ns, unit="ns").rename("t")
        frame.attrs.update(run=self.name, topic=topic)
        return frame

    def _frame(self, pd, topic: str, column) -> pandas.DataFrame:
        values = self.channel(topic)
        t = values.pop("t", None)
        index = pd.Index(np.array(t), name="t") if t is not None else None
        return pd.DataFrame({column(name): np.array(v) for name, v in values.items()}, index=index)

    def _fields_of(self, topic: str) -> tuple[str, ...]:
        if topic in self._fields:
            return self._fields[topic]
        where = str(self.path) if self.path else f"the simulated run {self.name!r}"
        close = difflib.get_close_matches(topic, self._fields, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise KeyError(
            f"{where} has no channel {topic!r}{hint or '.'} Its channels: "
            f"{', '.join(self._fields)}."
        )

    def __repr__(self) -> str:
        where = f"from {self.path}" if self.path else "simulated in memory"
        variant = f" ({self.variant})" if self.variant else ""
        lines = [f"<diffobs.Run {self.name!r}{variant} {where}>", f"  {self._outcome()}"]
        width = max(map(len, self._fields), default=0)
        lines += [f"  {topic:<{width}}  {' '.join(f)}" for topic, f in self._fields.items()]
        return "\n".join(lines)

    def _outcome(self) -> str:
        """``ok, t = 0 … 20 s, 20001 ticks; checks: 3 of 4 passed (failed: …)``."""
        ticks = max(self._ticks.values(), default=0)
        parts = [f"{self.status}, t = 0 … {self.summary.get('t_end', 0):g} s, {ticks} ticks"]
        checks = self.summary.get("checks", [])
        if checks:
            failed = [c.get("name", "?") for c in checks if not c.get("passed")]
            text = f"checks: {len(checks) - len(failed)} of {len(checks)} passed"
            parts.append(text + (f" (failed: {', '.join(failed)})" if failed else ""))
        return "; ".join(parts)


def _read_only(values: np.ndarray) -> np.ndarray:
    """A view of ``values`` that cannot be written: a run's signals are its record."""
    view = values.view()
    view.flags.writeable = False
    return view
