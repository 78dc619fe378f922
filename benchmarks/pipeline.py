"""Whole ``diffobs run`` commands: the paper's open loop against its writing floor, and the
peak memory of a long run against a short one's.

- **writing floor**: Python's start-up (``python -c "import mcap.writer"``) plus mcap's
  plain ``Writer`` (zstd chunks, its defaults) writing the run's own messages, byte for
  byte, already encoded: what any tool writing this file from Python at least spends. The
  run is ``diffobs run experiments/paper_open_loop.yaml`` as shipped (checks included);
  the run, the start-up and the writing take turns within each round.
- **memory**: the peak resident set size of ``diffobs run`` of the open loop for 200 s
  over the same for 20 s (logged at 1 kHz, no checks): flat in the run's length when the
  simulation and the writer stream in bounded blocks.
"""

from __future__ import annotations

from pathlib import Path

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from .measure import OPEN_LOOP, PYTHON, command, diffobs_run, peak_rss_mb, run, take_turns, wall
from .targets import Side, Target

RUN_LIMIT = 1.5  # the whole run / its writing floor
MEMORY_LIMIT = 1.2  # peak RSS of the long run / the short run's
MEMORY_DURATIONS = (200.0, 20.0)  # s: the long run and the short


def read_messages(path: Path) -> tuple[object, list[tuple[int, int, bytes]]]:
    """The summary of the MCAP at ``path`` and its messages ``(channel id, log time, data)``
    in file order."""
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        messages = [
            (m.channel_id, m.log_time, m.data)
            for _, _, m in reader.iter_messages(log_time_order=False)
        ]
    return summary, messages


def write_plain(path: Path, summary, messages: list[tuple[int, int, bytes]]) -> None:
    """``messages`` on the channels and schemas of ``summary``, written to ``path`` by mcap's
    plain ``Writer`` with zstd chunks."""
    with open(path, "wb") as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD)
        writer.start()
        ids = {}
        for cid, channel in summary.channels.items():
            schema = summary.schemas[channel.schema_id]
            sid = writer.register_schema(schema.name, schema.encoding, schema.data)
            ids[cid] = writer.register_channel(channel.topic, channel.message_encoding, sid)
        for cid, t, data in messages:
            writer.add_message(ids[cid], t, data, t)
        writer.finish()


def run_against_floor(tmp: Path, quick: bool, rounds: int = 5) -> Target:
    """The whole run of the open loop / its writing floor (with ``quick``, 2 s of it without
    its checks, which need samples after 10 s)."""
    out = tmp / "open-loop.mcap"
    argv = diffobs_run(OPEN_LOOP, out, ["duration=2", "checks=[]"] if quick else [])
    run(argv)  # the warm-up (numba's cache), and the messages for the floor to write
    summary, messages = read_messages(out)
    median = take_turns(
        {
            "run": command(argv),
            "startup": command([PYTHON, "-c", "import mcap.writer"]),
            "write": wall(lambda: write_plain(tmp / "floor.mcap", summary, messages)),
        },
        1 if quick else rounds,
    )
    floor = median["startup"] + median["write"]
    return Target(
        "whole run of the open loop / writing floor",
        RUN_LIMIT,
        Side("diffobs run", median["run"], "s"),
        Side("floor", floor, "s"),
        f"floor = start-up {median['startup']:.3g} s + mcap Writer {median['write']:.3g} s for the"
        f" run's {len(messages):,} messages",
    )


def memory(tmp: Path, quick: bool, rounds: int = 3) -> Target:
    """Peak RSS of a 200 s run / a 20 s run (20 s / 2 s with ``quick``), the smaller of
    ``rounds`` each."""
    long, short = (d / 10 for d in MEMORY_DURATIONS) if quick else MEMORY_DURATIONS

    def peak(seconds: float):
        argv = diffobs_run(
            OPEN_LOOP, tmp / f"rss-{seconds:g}.mcap", [f"duration={seconds:g}", "checks=[]"]
        )
        return lambda: peak_rss_mb(argv)

    rss = take_turns({"long": peak(long), "short": peak(short)}, 1 if quick else rounds)
    return Target(
        f"peak RSS of a {long:g} s run / a {short:g} s run",
        MEMORY_LIMIT,
        Side(f"{long:g} s", rss["long"], "MiB"),
        Side(f"{short:g} s", rss["short"], "MiB"),
    )
