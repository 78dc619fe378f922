"""MCAP writing speed: mcap's ``Writer`` against ``core/mcap_fast.py``'s ``FastRunWriter``.

140 000 pre-encoded ~150-byte JSON messages over 6 channels (a 20 s run's worth), written
tick by tick into a ``BytesIO``, in one process, best of ``repeats``:

- **mcap_writer**: ``mcap.writer.Writer.add_message`` in a plain loop (zstd chunks, defaults);
- **run_writer**: ``RunWriter.write_ticks`` (the same Writer, as core/run.py drives it);
- **fast_run_writer**: ``FastRunWriter.write_ticks`` (background compression, the default);
- **fast_run_writer_inline**: the same with compression on the calling thread.

Encoding the messages is not timed.  ``python tests/bench/bench_writer.py`` prints the times,
µs per message and the ratios.
"""

from __future__ import annotations

import io
import json
import time

from diffobs.core.record.contract import ChannelDef, RunWriter
from diffobs.core.record.writer import FastRunWriter
from mcap.writer import CompressionType, Writer

N_MESSAGES = 140_000
N_CHANNELS = 6
TICK_NS = 1_000_000
SCHEMA = json.dumps(
    {"type": "object", "properties": {"t": {"type": "number"}}, "required": ["t"]}
).encode()


class _InlineFastRunWriter(FastRunWriter):
    BACKGROUND_COMPRESSION = False


def _workload() -> tuple[list[ChannelDef], list[int], list[tuple[str, list[bytes]]]]:
    channels = [ChannelDef(f"/bench/{j}", f"bench.c{j}", SCHEMA) for j in range(N_CHANNELS)]
    n_ticks = N_MESSAGES // N_CHANNELS
    times = [i * TICK_NS for i in range(n_ticks)]
    dense = []
    for j, channel in enumerate(channels):
        messages = []
        for i, t in enumerate(times):
            values = ",".join(
                f'"f{k}":{(i * 7 + j * 13 + k) * 1.2345678901e-3!r}' for k in range(6)
            )
            messages.append(f'{{"t":{t / 1e9!r},{values}}}'.encode())
        dense.append((channel.topic, messages))
    return channels, times, dense


def _best(fn, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def bench_writer(repeats: int = 3) -> dict[str, float]:
    """Seconds (best of ``repeats``) to write the workload with each writer."""
    channels, times, dense = _workload()

    def mcap_writer() -> None:
        writer = Writer(io.BytesIO(), compression=CompressionType.ZSTD)
        writer.start(profile="", library="bench")
        ids = []
        for channel in channels:
            schema_id = writer.register_schema(channel.schema_name, "jsonschema", channel.schema)
            ids.append(writer.register_channel(channel.topic, "json", schema_id))
        columns = [messages for _, messages in dense]
        add = writer.add_message
        for i, t in enumerate(times):
            for channel_id, column in zip(ids, columns, strict=True):
                add(channel_id, t, column[i], t, i)
        writer.finish()

    def run_with(cls) -> None:
        writer = cls(io.BytesIO(), channels, "bench")
        writer.write_ticks(times, dense)
        writer.finish()

    return {
        "messages": float(len(times) * len(dense)),
        "mean_message_bytes": sum(len(m) for _, ms in dense for m in ms)
        / (len(times) * len(dense)),
        "mcap_writer": _best(mcap_writer, repeats),
        "run_writer": _best(lambda: run_with(RunWriter), repeats),
        "fast_run_writer": _best(lambda: run_with(FastRunWriter), repeats),
        "fast_run_writer_inline": _best(lambda: run_with(_InlineFastRunWriter), repeats),
    }


def main() -> None:
    result = bench_writer()
    n = result["messages"]
    print(f"{int(n)} messages of {result['mean_message_bytes']:.0f} bytes on {N_CHANNELS} channels")
    for name in ("mcap_writer", "run_writer", "fast_run_writer", "fast_run_writer_inline"):
        seconds = result[name]
        print(f"  {name:24s} {seconds * 1e3:8.1f} ms  {seconds / n * 1e6:6.2f} µs/message")
    print(f"mcap Writer / FastRunWriter: {result['mcap_writer'] / result['fast_run_writer']:.1f}x")
    print(f"RunWriter / FastRunWriter:   {result['run_writer'] / result['fast_run_writer']:.1f}x")


if __name__ == "__main__":
    main()
