"""Options and helpers shared by several commands."""

from __future__ import annotations

from pathlib import Path

import click

override_option = click.option(
    "--set",
    "overrides",
    multiple=True,
    metavar="KEY=VALUE",
    help="Patch a spec key, e.g. --set noise.std=0 --set observer.coulomb=false (repeatable).",
)

out_dir_option = click.option(
    "--out-dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("runs"),
    show_default=True,
    help="Folder for the output when -o is not given.",
)


def resolve_spec_path(path: Path) -> Path:
    """``path`` itself, or a shipped example of that name when no such file exists."""
    if path.exists():
        return path
    from diffobs.core import example_path

    return example_path(path.name) or path


def wheel_joints(ctx, param, value: str | None) -> tuple[str, str] | None:
    """``--joints RIGHT,LEFT`` as the two names."""
    if value is None:
        return None
    names = [n.strip() for n in value.split(",")]
    if len(names) != 2 or not all(names):
        raise click.BadParameter(f"{value!r}: give the two wheel joints as RIGHT,LEFT")
    return names[0], names[1]


def measurement_options(command):
    """--wheel-speeds, --gyro and --twist: a recording's measurements beyond the pose."""
    for option in reversed(
        (
            click.option(
                "--wheel-speeds",
                metavar="TOPIC",
                help="The wheel speeds (a JointState's velocity, else its positions).",
            ),
            click.option("--gyro", metavar="TOPIC", help="The gyro's ω (an Imu)."),
            click.option(
                "--twist", metavar="TOPIC", help="The body twist (Odometry or TwistStamped)."
            ),
        )
    ):
        command = option(command)
    return command


def recording_options(command):
    """--pose, --effort, --joints and --time: what to read of a recording (estimate, identify)."""
    for option in reversed(
        (
            click.option(
                "--pose", metavar="TOPIC", help="The measured pose; /tf:PARENT:CHILD for tf."
            ),
            click.option(
                "--effort", metavar="TOPIC", help="The wheel torques (a JointState's effort)."
            ),
            click.option(
                "--joints",
                metavar="RIGHT,LEFT",
                callback=wheel_joints,
                help="The wheel joints' names.",
            ),
            click.option(
                "--time",
                "time_source",
                type=click.Choice(["header", "log"]),
                default="header",
                show_default=True,
                help="Sample times: the header stamps (messages without a header use their log "
                "time) or the log times.",
            ),
        )
    ):
        command = option(command)
    return command
