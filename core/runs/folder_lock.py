"""One experiment at a time in an output folder: a lock held for the whole experiment.

Two experiments writing into one ``OUT_DIR/<name>/`` would overwrite each other's runs and
index. The first to start takes an exclusive ``flock`` on ``<folder>/.diffobs.lock`` and
writes its process id there; a second finds the lock taken and refuses before it writes
anything. The OS releases the lock when the holder's process ends, however it ends, so a
killed experiment blocks nobody. A holder that finishes removes the file while it still
holds the lock, so no lock file stays behind; a process that locked a file then removed
(its path now names another file, or none) lets it go and takes the path's again.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
from collections.abc import Iterator
from pathlib import Path

from ..errors import InputFileError, cannot_create

LOCK_NAME = ".diffobs.lock"


@contextlib.contextmanager
def folder_lock(folder: Path) -> Iterator[None]:
    """Hold ``folder``'s experiment lock (the folder made if need be) for the ``with`` block.

    Raises :class:`InputFileError` (exit 2) naming the folder and the holder's process id
    if another process holds it, or if the folder cannot be made;
    :class:`~diffobs.core.errors.WriteError` (exit 1) if the file system refuses to write
    there.
    """
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise cannot_create(str(folder), exc) from None
    path = folder / LOCK_NAME
    fd = _take(path, folder)
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        with contextlib.suppress(OSError):
            path.unlink()  # still ours: whoever opens the path next makes a new file
        os.close(fd)


def _take(path: Path, folder: Path) -> int:
    """An open descriptor of ``path`` holding its exclusive lock."""
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise cannot_create(str(folder), exc) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            os.close(fd)
            raise InputFileError(
                str(folder),
                f"another diffobs experiment (process {holder}) is writing this folder; "
                "wait for it to finish or give another --out-dir",
            ) from None
        except OSError:
            os.close(fd)
            raise
        try:
            same = os.stat(path).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:
            return fd
        os.close(fd)  # the file was removed by its last holder after we opened it
