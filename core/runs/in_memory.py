"""One run of one spec held in memory: the channels and summary that :func:`~.run.run_spec`
writes to its file, and no file (what the Python API's ``diffobs.simulate`` returns).

The run is the same :class:`~..sim.simulate.Simulation`, its rows sliced into the same
channels (:func:`~.channels.run_layout`) and tallied into the same summary
(:class:`~.tally.RunTally`); ``spec`` and ``summary`` go through the JSON of the file's
``diffobs.spec`` and ``diffobs.summary`` records, so they equal what a reader of the file
gets. The file's numbers read back as the same float64, so every value equals the file's.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..signals import COL, n_columns
from ..sim.simulate import Simulation
from ..spec.load import LoadedSpec
from .channels import Fields, run_layout
from .output import spec_record, summary_record
from .tally import RunTally


@dataclass(frozen=True)
class RunArrays:
    """A run's records and signals: ``spec`` and ``summary`` as its file's metadata holds
    them, ``channels`` (topic → its (field, column) pairs, in the file's order), and
    ``columns``, one row per column of the log (``COL[name]``) over the run's log ticks."""

    spec: dict
    summary: dict
    channels: dict[str, Fields]
    columns: np.ndarray  # (n_columns(), ticks)

    @property
    def ticks(self) -> int:
        return self.columns.shape[1]

    def channel(self, topic: str) -> dict[str, np.ndarray]:
        """Field → its values over the log ticks, as the file's ``topic`` carries them."""
        return {name: self.columns[COL[column]] for name, column in self.channels[topic]}


def run_in_memory(
    loaded: LoadedSpec, *, variant: str = "base", should_stop: Callable[[], bool] | None = None
) -> RunArrays:
    """Simulate ``loaded.spec`` and keep every signal: ``n_columns()`` floats per log tick.

    A run that diverges keeps the ticks it logged; one that ``should_stop`` ends is
    ``interrupted``, as its file would say."""
    spec = loaded.spec
    layout = run_layout(spec)
    tally = RunTally(spec, variant, layout)
    sim = Simulation(spec, should_stop=should_stop or (lambda: False))
    columns = np.empty((n_columns(), sim.grid.n_ticks))
    for first, rows in sim:
        columns[:, first : first + len(rows)] = rows.T
        tally.add(rows)
    _, summary = tally.of_simulation(sim)
    return RunArrays(
        spec=json.loads(spec_record(loaded, variant)["json"]),
        summary=json.loads(summary_record(summary)["json"]),
        channels=dict(layout.channels),
        columns=columns[:, : sim.ticks_done],
    )
