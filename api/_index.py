"""An experiment folder's index, as :func:`load_experiment` reads it: the rows of its
``index.json``, one per planned run in plan order, and ``index.csv`` as a DataFrame
(docs/mcap.md §Files)."""

from __future__ import annotations

import difflib
import json
import os
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from diffobs.core import InputFileError

from ._frames import import_pandas
from ._load import load
from ._run import Run

if TYPE_CHECKING:
    import pandas

WHAT_IT_IS = (
    "an experiment folder is what `diffobs run SPEC --out-dir DIR` writes for a spec with "
    "variants, a sweep or a Monte Carlo (DIR/<name>/, holding index.json); "
    "one run's .mcap opens with diffobs.load"
)


class ExperimentIndex:
    """The runs of one experiment folder: ``rows`` (``index.json``'s, each a dict with
    ``file``, ``variant``, ``overrides``, ``status``, ``t_end``, ``checks_passed``,
    ``checks_total``, ``checks`` and ``metrics``), the spec's ``name``, ``spec_file`` and
    ``seed``. Iterating gives the rows; :meth:`load` (or ``index[run]``) reads a run's file,
    :meth:`to_pandas` gives the table."""

    def __init__(self, folder: Path, document: dict) -> None:
        self.folder = folder
        self.name = str(document.get("spec", folder.name))
        self.spec_file = str(document.get("file", ""))
        self.seed = document.get("seed")
        self.rows: list[dict] = document["runs"]

    def __len__(self) -> int:
        return len(self.rows)

    def __iter__(self) -> Iterator[dict]:
        return iter(self.rows)

    def __getitem__(self, run: int | str) -> Run:
        """``index[run]`` is :meth:`load` (``run``)."""
        return self.load(run)

    def load(self, run: int | str) -> Run:
        """The run of row ``run`` (its position in ``rows``), of the file named ``run`` (with
        or without ``.mcap``) or of the variant named ``run`` (when it has one run), read from
        its MCAP (:func:`diffobs.load`)."""
        row = self._row(run)
        if not row.get("file"):
            raise InputFileError(
                str(self.folder / "index.json"),
                f"run {run!r} ({row.get('status')}) has no file: a run not run, or a Monte "
                "Carlo's run not kept",
            )
        return load(self.folder / row["file"])

    def frame(self, topic: str) -> pandas.DataFrame:
        """Every run's ``topic`` stacked in long format: a row per run and tick, its fields
        as columns beside ``t`` [s], the run's ``file`` and ``variant`` and a column per
        override (swept or drawn value), as seaborn and xarray take it; runs without a file
        (not run, or not kept) are left out. Needs pandas: ``pip install diffobs[pandas]``."""
        pd = import_pandas("ExperimentIndex.frame")
        parts = []
        for row in self.rows:
            if not row.get("file"):
                continue
            part = self.load(row["file"]).to_pandas(topic).reset_index()
            part.insert(0, "file", row["file"])
            part.insert(1, "variant", row.get("variant"))
            for i, (key, value) in enumerate((row.get("overrides") or {}).items()):
                part.insert(2 + i, key, value)
            parts.append(part)
        if not parts:
            raise InputFileError(str(self.folder / "index.json"), "no run of it has a file")
        return pd.concat(parts, ignore_index=True)

    def to_pandas(self) -> pandas.DataFrame:
        """``index.csv`` as a DataFrame, one row per run: the file, variant, a column per
        override, status, t_end, each error signal's metrics and the checks passed of the
        checks judged (docs/mcap.md §Files). An empty cell is NaN. Needs pandas: ``pip
        install diffobs[pandas]``."""
        pd = import_pandas("ExperimentIndex.to_pandas")
        path = self.folder / "index.csv"
        if not path.is_file():
            raise InputFileError(str(path), "no such file (index.json is there: written by hand?)")
        return pd.read_csv(path, keep_default_na=False, na_values=[""])

    def _row(self, run: int | str) -> dict:
        if isinstance(run, int):
            return self.rows[run]
        for row in self.rows:
            if row.get("file") in (run, f"{run}.mcap"):
                return row
        of_variant = [row for row in self.rows if row.get("variant") == run]
        if len(of_variant) == 1:
            return of_variant[0]
        where = self.folder / "index.json"
        if of_variant:
            named = ", ".join(str(row.get("file")) for row in of_variant[:5])
            raise KeyError(
                f"{where}: variant {run!r} has {len(of_variant)} runs; name one by its file "
                f"({named}{', …' if len(of_variant) > 5 else ''})."
            )
        files = [str(row.get("file")) for row in self.rows if row.get("file")]
        close = difflib.get_close_matches(str(run), files, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise KeyError(f"{where} lists no run of file or variant {run!r}{hint}.")

    def __repr__(self) -> str:
        statuses: dict[str, int] = {}
        for row in self.rows:
            statuses[row.get("status", "?")] = statuses.get(row.get("status", "?"), 0) + 1
        counts = ", ".join(f"{n} {status}" for status, n in statuses.items())
        spec = f" ({self.spec_file}, seed {self.seed})" if self.spec_file else ""
        lines = [f"<diffobs.ExperimentIndex {self.name!r}{spec} in {self.folder}>"]
        lines.append(f"  {len(self.rows)} runs: {counts or 'none'}")
        shown = self.rows[:10]
        width = max((len(str(r.get("file") or "-")) for r in shown), default=0)
        for row in shown:
            checks = f"checks {row.get('checks_passed')}/{row.get('checks_total')}"
            lines.append(f"  {row.get('file') or '-':<{width}}  {row.get('status')}  {checks}")
        if len(self.rows) > len(shown):
            lines.append(f"  … {len(self.rows) - len(shown)} more")
        return "\n".join(lines)


def load_experiment(folder: str | os.PathLike) -> ExperimentIndex:
    """The index of the experiment folder ``folder``: ``OUT_DIR/<name>/``, which ``diffobs
    run`` writes for a spec with variants, a sweep or a Monte Carlo (its ``index.json`` may be
    given instead). A folder without an index, or an index that is not one, is refused with
    an ``InputFileError`` (an ``OSError``) naming the file."""
    path = Path(folder).expanduser()
    if path.name in ("index.json", "index.csv") and path.is_file():
        path = path.parent
    if not path.is_dir():
        reason = "no such folder" if not path.exists() else "a file, not an experiment folder"
        raise InputFileError(str(path), f"{reason}: {WHAT_IT_IS}")
    index = path / "index.json"
    if not index.is_file():
        raise InputFileError(str(index), f"no such file: {WHAT_IT_IS}")
    try:
        document = json.loads(index.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise InputFileError(str(index), f"cannot read it ({exc})") from None
    except (ValueError, RecursionError) as exc:
        raise InputFileError(str(index), f"not valid JSON ({exc})") from None
    runs = document.get("runs") if isinstance(document, dict) else None
    if not isinstance(runs, list) or not all(isinstance(row, dict) for row in runs):
        raise InputFileError(str(index), "not a diffobs index (it has no list of runs)")
    return ExperimentIndex(path, document)
