"""The frame of every run file: written to ``OUT.mcap.part`` under a lock, renamed to
``OUT.mcap`` when whole, a failed write mapped to one error (docs/design.md §Run files).

``diffobs run``, a Monte Carlo's kept runs and ``diffobs estimate`` all write through
:func:`run_file`, and every other file written whole (indexes, pages, FIT.yaml, a study's
tables) through :func:`write_whole`. What goes between the opening and the rename (the
records, a status of ``interrupted`` when stopped) is the caller's; the frame makes sure a
file named ``OUT.mcap`` is always whole, and that a killed process leaves a readable,
unlocked ``.part``.
"""

from __future__ import annotations

import fcntl
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO

from ..errors import DiffobsError, InputFileError, WriteError, cannot_create


@contextmanager
def run_file(out: Path, part: Path | None = None) -> Iterator[BinaryIO]:
    """The stream of ``out.part`` (or ``part``), locked and truncated; renamed to ``out``
    when the block ends without an error. A write that fails (a full disk, a quota) removes
    the partial file and raises a :class:`~diffobs.core.errors.WriteError` saying how far it
    got; any other error leaves a ``.part`` of a run (readable, for ``diffobs recover``)."""
    out = Path(out)
    part = part_of(out) if part is None else Path(part)
    stream = open_exclusive(part, out)
    try:
        with stream:
            yield stream
            # rename while still holding the lock, so no second run slips in between
            stream.flush()
            os.replace(part, out)
    except OSError as exc:
        if isinstance(exc, DiffobsError):
            raise
        raise write_failed(part, out, exc) from None


def part_of(out: Path) -> Path:
    """``OUT.part``: where a file is written until it is whole."""
    return out.with_name(out.name + ".part")


def made_whole(part: Path, out: Path) -> None:
    """``part`` renamed to ``out``, for a writer that holds its stream open across calls
    (a Monte Carlo's statistics file) rather than in :func:`run_file`'s block."""
    os.replace(part, out)


def write_whole(out: Path, data: str | bytes) -> Path:
    """``data`` (text as UTF-8) into ``out`` through :func:`run_file`: a locked ``.part``,
    renamed when whole, or one error (a path that cannot be a file: exit 2; a full disk:
    exit 1, nothing left behind). Every file diffobs writes whole goes through here or
    :func:`run_file`."""
    with run_file(out) as stream:
        stream.write(data.encode("utf-8") if isinstance(data, str) else data)
    return Path(out)


def write_failed(part: Path, out: Path, exc: OSError) -> WriteError:
    """The error of a write that failed (a full disk, a quota): the partial file is removed,
    and the message says how far the file got."""
    try:
        written = part.stat().st_size
        part.unlink()
    except OSError:
        written = None
    got = f"after {written:,} bytes" if written is not None else "before its first bytes"
    reason = exc.strerror or str(exc)
    return WriteError(str(out), f"cannot write ({reason}) {got}; the partial file was removed")


def open_exclusive(part: Path, out: Path) -> BinaryIO:
    """``part`` opened for writing, truncated, and locked against a second run aimed at ``out``.

    The lock (flock on the .part file itself) is released when the file is closed or the
    process dies, so a killed run leaves its .part readable and blocks nobody.
    """
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(part, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise cannot_create(str(out), exc) from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise InputFileError(
            str(out),
            "another diffobs run is writing this file now (its .part is locked); "
            "wait for it to finish or give another -o / --out-dir",
        ) from None
    os.ftruncate(fd, 0)
    return os.fdopen(fd, "wb")
