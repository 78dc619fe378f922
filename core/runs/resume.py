"""What ``--resume`` keeps of an experiment's folder: the runs its index lists that the
experiment plans again, as they were (docs/design.md §Experiments).

A row of the old index is kept for a planned run when all of these hold:

- it names the run's file (``<stem>.mcap``) with the run's variant and drawn values;
- the run ended (``ok`` or ``diverged``): an interrupted, failed, pending or not-run row is
  run again;
- the file is whole (its summary section and footer read back; a ``.part`` or a truncated
  file is not), its ``diffobs.spec`` record is the one this run would write (the spec as
  run, seed included, its file and ``--set`` options) and its summary's status is the row's.

A kept row is the old index's, byte for byte, so a resumed experiment's index equals an
uninterrupted one's. An index of another spec (another file or seed) is refused: resuming
it would mix two experiments' runs; without ``--resume`` a run replaces it as a whole.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import orjson
from mcap.reader import SeekingReader

from ..errors import InputFileError
from ..spec.experiment import Experiment, PlannedRun
from .folder import INDEX
from .output import spec_record

ENDED = ("ok", "diverged")  # a run that ran to its end (or its divergence) is not run again


@dataclass(frozen=True)
class Resumed:
    """The rows kept (plan index → the old index's row) and one line saying what was kept."""

    rows: dict[int, dict] = field(default_factory=dict)
    note: str = ""
    document: dict | None = None  # the old index, when there was a readable one

    def said(self, note) -> dict[int, dict]:
        """The kept rows, having given :attr:`note` to ``note`` (if any)."""
        if note is not None:
            note(self.note)
        return self.rows


def resumable(folder: Path, experiment: Experiment) -> Resumed:
    """The runs of ``folder``'s index that ``experiment`` plans again, as they are; raises
    :class:`~diffobs.core.errors.InputFileError` (exit 2) for an index of another spec."""
    planned = list(experiment.runs)
    document = read_index(folder)
    if document is None:
        return Resumed(note=f"resume: {folder} has no readable {INDEX}; nothing kept, "
                            f"running all {len(planned)} runs")  # fmt: skip
    _same_spec(folder, document, experiment)
    old = {row.get("file"): row for row in document.get("runs", []) if row.get("file")}
    rows: dict[int, dict] = {}
    otherwise = 0
    for i, run in enumerate(planned):
        row = old.get(f"{run.stem}.mcap")
        if row is None or row.get("status") not in ENDED:
            continue
        if keeps(folder, run, row):
            rows[i] = row
        else:
            otherwise += 1
    rest = len(planned) - len(rows)
    why = f" (for {otherwise} of them the file is not whole or was planned otherwise)"
    why = why if otherwise else ""
    note = f"resume: kept {len(rows)} of {len(planned)} runs; running {rest}{why}"
    return Resumed(rows, note, document)


def read_index(folder: Path) -> dict | None:
    """``folder``'s index.json, or None if it has none that reads."""
    try:
        document = json.loads((folder / INDEX).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(document, dict) or not isinstance(document.get("runs"), list):
        return None
    return document


def _same_spec(folder: Path, document: dict, experiment: Experiment) -> None:
    was = (document.get("file"), document.get("seed"))
    now = (experiment.base.path.name, experiment.base.spec.seed)
    if was != now:
        raise InputFileError(
            str(folder / INDEX),
            f"its runs were planned from {was[0]} (seed {was[1]}), not {now[0]} (seed {now[1]}); "
            "--resume keeps the runs of the same spec: run without --resume to replace them",
        )


def keeps(folder: Path, run: PlannedRun, row: dict) -> bool:
    """Whether the old index ``row`` stands for ``run``: its variant and draws, and a whole
    file of the same spec record and status."""
    if row.get("variant") != run.variant or row.get("overrides") != _as_json(run.overrides):
        return False
    records = whole_records(folder / f"{run.stem}.mcap")
    if records is None:
        return False
    expected = spec_record(run.loaded, run.variant)
    summary = records.get("diffobs.summary", {})
    return records.get("diffobs.spec") == expected and summary.get("status") == row["status"]


def whole_records(path: Path) -> dict[str, dict[str, str]] | None:
    """The metadata records of an MCAP file whose summary section and footer read back (by
    name), or None for a file that is missing, truncated or unreadable."""
    try:
        with open(path, "rb") as stream:
            reader = SeekingReader(stream, validate_crcs=True)
            if reader.get_summary() is None:
                return None
            return {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    except Exception:  # any reason the file does not read back: not whole
        return None


def _as_json(value):
    """``value`` as it reads back from the index (tuples as lists, numpy numbers as numbers)."""
    return orjson.loads(orjson.dumps(value, option=orjson.OPT_SERIALIZE_NUMPY))


def monte_carlo_done(folder: Path, experiment: Experiment, resumed: Resumed) -> list[dict] | None:
    """The old index's rows if it is a whole Monte Carlo of this plan: every run ``ok`` with
    the planned draws, each kept file kept (:func:`keeps`), and a whole statistics file of
    the same spec record; else None (the runs run again: the statistics need all of them)."""
    document, planned = resumed.document, list(experiment.runs)
    if document is None or not document.get("statistics"):
        return None
    rows = document["runs"]
    if len(rows) != len(planned):
        return None
    for i, (run, row) in enumerate(zip(planned, rows, strict=True)):
        if row.get("status") != "ok" or row.get("overrides") != _as_json(run.overrides):
            return None
        if row.get("file") and i not in resumed.rows:
            return None
    records = whole_records(folder / str(document["statistics"]))
    if records is None:
        return None
    expected = spec_record(experiment.base, "monte-carlo")
    expected["monte_carlo"] = experiment.monte_carlo.model_dump_json()  # type: ignore[union-attr]  # a Monte Carlo's
    return rows if records.get("diffobs.spec") == expected else None
