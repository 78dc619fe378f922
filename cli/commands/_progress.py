"""A progress bar on stderr when it is a terminal; a no-op callback otherwise."""

from __future__ import annotations

import sys

import click


class ProgressBar:
    """A click progress bar over ``total`` steps, updated with ``(done, total)``; disabled
    (``enabled`` false) it draws nothing, for a pipe or a quiet command."""

    def __init__(self, enabled: bool, label: str) -> None:
        self.enabled, self.label, self._bar, self._shown = enabled, label, None, 0

    def __enter__(self):
        if not self.enabled:
            return None
        self._bar = click.progressbar(
            length=1, label=self.label, file=sys.stderr, show_percent=True, show_eta=True
        ).__enter__()
        return self.update

    def update(self, done: int, total: int) -> None:
        self._bar.length = total
        self._bar.update(done - self._shown)
        self._shown = done

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.__exit__(*exc)


class SparseLines:
    """Off a terminal, progress as a line ``<label>: done/total <unit>`` at each tenth of the
    work (at most ten lines, the last at the end); ``enabled`` false, nothing."""

    def __init__(self, enabled: bool, label: str, unit: str) -> None:
        self.enabled, self.label, self.unit, self._tenth = enabled, label, unit, 0

    def update(self, done: int, total: int) -> None:
        tenth = 10 * done // max(total, 1)
        if self.enabled and tenth > self._tenth:
            self._tenth = tenth
            click.echo(f"{self.label}: {done}/{total} {self.unit}", err=True)
