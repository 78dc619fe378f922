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
        _SHOWN.append(self)
        return self.update

    def update(self, done: int, total: int) -> None:
        self._bar.length = total
        self._bar.update(done - self._shown)
        self._shown = done

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            _SHOWN.remove(self)
            self._bar.__exit__(*exc)

    def say(self, line: str) -> None:
        """``line`` on a line of its own above the bar, which is drawn again below it."""
        sys.stderr.write("\r\033[K" + line + "\n")  # the bar's line cleared first
        self._bar.render_progress()


_SHOWN: list[ProgressBar] = []  # the bar on the terminal now, if any


def say(line: str) -> None:
    """``line`` on stderr, above the progress bar if one is shown."""
    if _SHOWN:
        _SHOWN[-1].say(line)
    else:
        click.echo(line, err=True)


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
