"""How a command that runs something ends: a stop on Ctrl-C or SIGTERM seen between blocks,
the run's last line and its exit code (``diffobs run`` and ``diffobs estimate`` alike)."""

from __future__ import annotations

import signal
import sys

import click

EXIT_SIGNAL = {signal.SIGINT: 130, signal.SIGTERM: 143}  # 128 + signal number, as shells do


def exit_as_result(result, stop: StopOnSignal, name: str, what: str) -> None:
    """Exit as a single run (or estimate) ended: 130 / 143 if stopped, else its exit code,
    having named ``what`` diverged and each failed check of ``name``."""
    if result.status == "interrupted":
        sys.exit(EXIT_SIGNAL.get(stop.signum, 130))
    if result.status == "diverged":
        click.echo(
            f"Error: {what} diverged at t = {result.t_reached:g} s "
            f"(state non-finite or beyond 1e9); file kept: {result.path}",
            err=True,
        )
    for check in result.failed_checks:
        say_failed(check, name)
    sys.exit(result.exit_code)


def say_failed(check: dict, run: str) -> None:
    click.echo(f"check failed: {check['name']} in {run}: {check['detail']}", err=True)


def summary_line(result) -> str:
    """The run's last line, its first word agreeing with the exit code: ``ok`` only when
    the run completed and every check it judged passed."""
    metrics = result.summary["metrics"]
    status = result.status
    if status == "ok" and result.failed_checks:
        status = "checks failed"
    parts = [f"{status}: t = {result.t_reached:g} s"]
    if metrics:
        parts.append(f"final |v̄| = {abs(metrics['v_bar']['final']):.3g} m/s")
        parts.append(f"|ω̄| = {abs(metrics['omega_bar']['final']):.3g} rad/s")
    checks = result.summary.get("checks", [])
    if checks:
        parts.append(f"checks {len(checks) - len(result.failed_checks)}/{len(checks)} passed")
    not_judged = result.summary.get("not_judged", [])
    if not_judged:
        parts.append(f"{len(not_judged)} not judged")
    return ", ".join(parts) + f" -> {result.path}"


class StopOnSignal:
    """Turns SIGINT/SIGTERM into a stop request the simulation sees between blocks."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self._previous: dict = {}

    def requested(self) -> bool:
        return self.signum is not None

    def _handle(self, signum, frame) -> None:
        self.signum = signum

    def __enter__(self):
        for signum in EXIT_SIGNAL:
            self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
