"""The exceptions of diffobs: one base, a few subclasses that read like the built-ins.

The CLI turns each into one ``Error: ...`` line and the exit code it carries
(docs/design.md §Exit codes: 2 bad input; a failed check or a diverged run is a result,
not an error, and the CLI exits 1 for it).
"""

from __future__ import annotations

import errno


class DiffobsError(Exception):
    """Base of every error diffobs raises on purpose."""

    exit_code = 2


class SpecError(DiffobsError, ValueError):
    """A spec (file, key or ``--set`` value) is not acceptable.

    ``where`` is ``file:line`` (or ``--set``), ``key`` the dotted key, ``reason`` what is wrong
    and what would be accepted.
    """

    def __init__(self, where: str, key: str | None, reason: str) -> None:
        self.where, self.key, self.reason = where, key, reason
        self.more: list[SpecError] = []  # the spec's other problems, each said the same way
        head = f"{where}: " if where else ""
        body = f"{key}: {reason}" if key else reason
        super().__init__(head + body)

    def lines(self) -> list[str]:
        """This problem and every other one of the spec, one line each."""
        return [str(self), *(str(p) for p in self.more)]

    def __reduce__(self):  # pickled by its arguments: it crosses from a worker process whole
        return _rebuilt, (type(self), self.where, self.key, self.reason, self.more)


def _rebuilt(cls, where, key, reason, more):
    error = cls(where, key, reason)
    error.more = list(more)
    return error


class InputFileError(DiffobsError, OSError):
    """A file given on the command line cannot be used (missing, unreadable, wrong kind)."""

    def __init__(self, path: str, reason: str) -> None:
        self.path, self.reason = path, reason
        super().__init__(f"{path}: {reason}")

    def __reduce__(self):  # OSError's own pickling would call __init__ with the message alone
        return type(self), (self.path, self.reason)


class WriteError(DiffobsError, OSError):
    """An output file could not be written (a full disk, a quota, a read-only folder): a
    failure of the run, not of its input, so the CLI exits 1."""

    exit_code = 1

    def __init__(self, path: str, reason: str) -> None:
        self.path, self.reason = path, reason
        super().__init__(f"{path}: {reason}")

    def __reduce__(self):
        return type(self), (self.path, self.reason)


# Write errors of the file system rather than of the path given: a full disk, a quota, a
# read-only or forbidden folder. They are a run's failure (exit 1), not bad input.
NO_ROOM = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EPERM})


def cannot_create(path: str, exc: OSError) -> DiffobsError:
    """The error for an output file or folder that could not be made: :class:`WriteError`
    (exit 1) when the file system refuses it, else :class:`InputFileError` (exit 2: the
    path given cannot be a file there)."""
    if exc.errno in NO_ROOM:
        return WriteError(
            path, f"cannot write ({exc.strerror}) before its first byte; nothing was written"
        )
    return InputFileError(path, f"cannot write here: {exc.strerror or exc}")
