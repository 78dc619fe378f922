"""``diffobs info``: a readable summary of a run's MCAP file."""

from __future__ import annotations

from pathlib import Path

import click


@click.command()
@click.argument("run_file", metavar="FILE", type=click.Path(path_type=Path))
def info(run_file: Path) -> None:
    """Summarise FILE: a diffobs run, or any recording `diffobs estimate` reads.

    A run (or a Monte Carlo statistics file): its spec, provenance, status, channels and
    the error metrics. Any other recording (an MCAP file, a rosbag2 directory, a .db3 or a
    ROS 1 .bag) as `ros2 bag info` tells it: form, files, size, storage and compression,
    duration, start and end, each topic with its type, count, rate and encoding; then the
    topics `diffobs estimate` would take for the pose, the torques and the truth, or why
    none fits (then give --pose, --effort, --truth). Only the indexes are read where the
    file has them, so a bag of any size is described in moments.

    A rosbag2 directory is given as itself (`diffobs info bags/day1`), a split bag's files
    being one recording.

    \b
    Examples:
      diffobs info runs/paper-open-loop.mcap
    """
    from diffobs.core import metadata_of
    from diffobs.reports import describe_run, open_run
    from diffobs.reports.read.describe import describe_recording

    try:
        is_run = run_file.is_file() and "diffobs.spec" in (metadata_of(run_file) or {})
    except OSError:  # unreadable: describe_recording says why
        is_run = False
    if is_run:  # from the file's summary and statistics: no message is kept
        click.echo(describe_run(open_run(run_file, summary_only=True)))
    else:
        click.echo(describe_recording(run_file))
