"""``diffobs run``: simulate a spec and write its MCAP."""

from __future__ import annotations

import signal
import sys
from pathlib import Path

import click

from ._common import override_option, resolve_spec_path

EXIT_SIGNAL = {signal.SIGINT: 130, signal.SIGTERM: 143}  # 128 + signal number, as shells do


@click.command()
@click.argument("spec", type=click.Path(dir_okay=False, path_type=Path))
@override_option
@click.option(
    "-o",
    "--output",
    "output",
    type=click.Path(dir_okay=False, path_type=Path),
    help="The MCAP file to write (default: OUT_DIR/<spec name>.mcap).",
)
@click.option(
    "--out-dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("runs"),
    show_default=True,
    help="Folder for the output when -o is not given.",
)
@click.option("-q", "--quiet", is_flag=True, help="No progress bar and no summary line.")
def run(
    spec: Path, overrides: tuple[str, ...], output: Path | None, out_dir: Path, quiet: bool
) -> None:
    """Simulate SPEC and stream every signal to an MCAP file.

    The file is written as OUT.mcap.part and renamed when whole. Ctrl-C or SIGTERM stops
    the run within a second and still finishes the file (its summary says `interrupted`;
    exit 130 / 143). A diverged run (non-finite state) ends its file and exits 1.

    \b
    Examples:
      diffobs run experiments/paper_open_loop.yaml
      diffobs run experiments/paper_open_loop.yaml --set noise.std=0 -o clean.mcap
    """
    from diffobs.core import load_spec, run_spec

    loaded = load_spec(resolve_spec_path(spec), overrides)
    out = output or out_dir / f"{loaded.spec.name}.mcap"
    stop = _StopOnSignal()
    show_progress = not quiet and sys.stderr.isatty()
    with stop, _progress_bar(show_progress, loaded.spec.name) as progress:
        result = run_spec(
            loaded,
            out,
            progress=progress,
            should_stop=stop.requested,
            command=["diffobs", *sys.argv[1:]],
        )
    if not quiet:
        click.echo(_summary_line(result))
    if result.status == "interrupted":
        sys.exit(EXIT_SIGNAL.get(stop.signum, 130))
    if result.status == "diverged":
        click.echo(
            f"Error: {loaded.spec.name} diverged at t = {result.t_reached:g} s "
            f"(state non-finite or beyond 1e9); file kept: {result.path}",
            err=True,
        )
        sys.exit(1)


def _summary_line(result) -> str:
    metrics = result.summary["metrics"]
    parts = [f"{result.status}: t = {result.t_reached:g} s"]
    if metrics:
        parts.append(f"final |v̄| = {abs(metrics['v_bar']['final']):.3g} m/s")
        parts.append(f"|ω̄| = {abs(metrics['omega_bar']['final']):.3g} rad/s")
    return ", ".join(parts) + f" -> {result.path}"


class _StopOnSignal:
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


class _progress_bar:
    """A click progress bar on a terminal; a no-op callback otherwise."""

    def __init__(self, enabled: bool, label: str) -> None:
        self.enabled, self.label, self._bar, self._shown = enabled, label, None, 0

    def __enter__(self):
        if not self.enabled:
            return None
        self._bar = click.progressbar(
            length=1, label=self.label, file=sys.stderr, show_percent=True, show_eta=True
        ).__enter__()
        return self._update

    def _update(self, done: int, total: int) -> None:
        self._bar.length = total
        self._bar.update(done - self._shown)
        self._shown = done

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.__exit__(*exc)
