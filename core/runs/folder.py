"""An experiment owns its folder: a re-run replaces the earlier results as a whole.

The files of an experiment's folder that are its results are those its ``index.json``
lists: each run's file, the Monte Carlo statistics file (its ``statistics``), and the report
page ``diffobs report`` writes beside each (the same name with ``.html``). A re-run into the
folder writes its runs and its index; once the new index has landed, every file the
previous index owned and the new one does not is removed. A crash before the new index
lands leaves the old results and their index as they were (plus the new runs written so
far). Files the index never listed (notes, a user's own plots) are never touched; readers
of a folder (``diffobs checks DIR``) read the files its index lists and nothing else
(docs/design.md §Experiment folders).
"""

from __future__ import annotations

import contextlib
import json
from collections.abc import Iterator
from pathlib import Path

from .folder_lock import folder_lock

INDEX = "index.json"


def _listed(folder: Path) -> list[str] | None:
    """The result files ``folder``'s index names (its runs' in order, then the Monte Carlo's
    statistics file), each a name in the folder; None without a readable index."""
    try:
        document = json.loads((folder / INDEX).read_text(encoding="utf-8"))
        names = [str(row["file"]) for row in document["runs"] if row.get("file")]
        if document.get("statistics"):
            names.append(str(document["statistics"]))
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None
    return [n for n in dict.fromkeys(names) if Path(n).name == n]


def owned_files(folder: Path) -> set[str]:
    """The names of the result files ``folder``'s index lists and the report page beside
    each (none without an index, or with one that cannot be read)."""
    names = set(_listed(folder) or ())
    return names | {str(Path(n).with_suffix(".html")) for n in names}


def listed_runs(folder: Path) -> list[Path] | None:
    """The run files ``folder``'s index lists that exist, in its order, the Monte Carlo's
    statistics file last; None if the folder has no index."""
    names = _listed(folder)
    if names is None:
        return None
    return [folder / n for n in names if (folder / n).is_file()]


@contextlib.contextmanager
def experiment_folder(folder: Path) -> Iterator[None]:
    """Hold ``folder`` (:func:`~.folder_lock.folder_lock`) for an experiment's run; when the
    block ends normally (its index written), remove what the previous index owned that the
    new one does not."""
    with folder_lock(folder):
        before = owned_files(folder)
        yield
        stale = before - owned_files(folder)
        for name in sorted(stale):
            with contextlib.suppress(FileNotFoundError):
                (folder / name).unlink()
