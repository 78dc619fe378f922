"""``diffobs``: the command group. Each command lives in its own small file, thin over the library.

Known errors (:class:`diffobs.core.errors.DiffobsError`) print one ``Error: ...`` line and exit
with their code (2 bad input, 1 a failed check or a diverged run); Ctrl-C exits 130; anything
else is a bug and keeps its traceback.
"""

from __future__ import annotations

import os
import sys

import click

from .commands import (
    checks,
    estimate,
    examples,
    identify,
    info,
    layout,
    recover,
    report,
    run,
    schema,
    tune,
    validate,
)


class _Group(click.Group):
    def invoke(self, ctx: click.Context):
        from diffobs.core import DiffobsError

        try:
            return super().invoke(ctx)
        except DiffobsError as exc:
            for line in exc.lines() if hasattr(exc, "lines") else [str(exc)]:
                click.echo(f"Error: {line}", err=True)
            sys.exit(exc.exit_code)
        except KeyboardInterrupt:  # Ctrl-C outside a run (run finishes its file itself)
            click.echo("\nError: interrupted; nothing was written", err=True)
            sys.exit(130)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="diffobs", prog_name="diffobs")
def main() -> None:
    """Simulate the I&I velocity observer of a differential-drive robot with viscous and
    Coulomb friction, from a YAML experiment spec, and write every signal to MCAP.

    \b
    Start here:
      diffobs examples                          the shipped specs (the paper's two scenarios)
      diffobs run paper_open_loop.yaml          simulate one: runs/paper-open-loop.mcap
      diffobs info runs/paper-open-loop.mcap    what a run holds
      diffobs report runs/paper-open-loop.mcap  its HTML report, the paper's figures
      diffobs schema                            every spec key, with its unit
      diffobs layout -o diffobs.json            a Foxglove layout for the runs
      diffobs checks runs/                      the checked claims of some runs, pass/fail
      diffobs estimate runs/paper-open-loop.mcap --spec paper_open_loop.yaml  observer on a log

    Exit codes: 0 success, 1 a check failed or a run diverged, 2 bad input,
    130 stopped by Ctrl-C (143 by SIGTERM for a run).
    """


for command in (
    run.run,
    estimate.estimate,
    identify.identify,
    tune.tune,
    report.report,
    validate.validate,
    info.info,
    examples.examples,
    schema.schema,
    layout.layout,
    checks.checks,
    recover.recover,
):
    main.add_command(command)


def entry() -> None:
    """The ``diffobs`` executable: :func:`main`, then out of the process without Python's
    teardown.

    By the time a command returns, its files are closed and renamed whole and its pool and
    threads are joined; what is left is the interpreter's teardown of numba, llvmlite and
    every module, a cost that would break the whole-run target (docs/performance.md). So the
    exit code goes straight to ``os._exit``, after stdout and stderr are flushed. An error that
    is a bug still leaves through Python, traceback and all; in-process callers (tests,
    ``CliRunner``) call :func:`main` and keep the teardown.
    """
    try:
        main()
        code = 0
    except SystemExit as exc:
        code = _exit_code(exc.code)
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (BrokenPipeError, OSError, ValueError):  # a reader gone (| head), or closed
            pass
    os._exit(code)


def _exit_code(code: object) -> int:
    """What ``sys.exit(code)`` would exit with: None 0, an int itself, else printed, 1."""
    if code is None:
        return 0
    if isinstance(code, int):
        return code & 0xFF
    print(code, file=sys.stderr)
    return 1
