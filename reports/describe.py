"""The text ``diffobs info`` prints for a run (or a Monte Carlo statistics file)."""

from __future__ import annotations

import json
from pathlib import Path

from diffobs.core import read_mcap

from .runfile import RunFile


def monte_carlo_plan(run: RunFile) -> str | None:
    """For a Monte Carlo statistics file, e.g. ``6 runs, 0 failed; varied observer.a1 ~
    uniform [5, 9]`` (from its summary and the ``monte_carlo`` entry of its spec record);
    None for a single run."""
    if run.summary.get("kind") != "monte-carlo" and "monte_carlo" not in run.spec_record:
        return None
    text = f"{run.summary.get('runs', '?')} runs, {run.summary.get('failed_runs', '?')} failed"
    try:
        vary = json.loads(run.spec_record.get("monte_carlo", "{}")).get("vary", {})
    except (ValueError, AttributeError):
        vary = {}
    draws = []
    for key, draw in vary.items():
        kind, values = next(((k, v) for k, v in draw.items() if v is not None), ("?", []))
        draws.append(f"{key} ~ {kind} [{', '.join(f'{x:g}' for x in values)}]")
    return text + (f"; varied {', '.join(draws)}" if draws else "")


def describe_run(run: RunFile) -> str:
    spec, prov, summary = run.spec, run.provenance, run.summary
    plan = monte_carlo_plan(run)
    seed = f"{spec.get('seed')}" + (" (each run draws its own)" if plan else "")
    lines = [
        f"{run.path}",
        f"  spec        {spec.get('name')} ({run.spec_record.get('file', '?')})"
        + (
            f", overrides {run.spec_record['overrides']}"
            if run.spec_record.get("overrides", "[]") != "[]"
            else ""
        ),
        f"  description {spec.get('description', '')}",
        f"  status      {summary.get('status', 'unknown')}, reached t = "
        f"{summary.get('t_end', float('nan')):g} s of {spec.get('duration', float('nan')):g} s",
        *([f"  monte carlo {plan}"] if plan else []),
        *([f"  file        {run.truncated}"] if run.truncated else []),
        f"  seed        {seed}, dt {spec.get('integrator', {}).get('dt')} s, "
        f"log {spec.get('log', {}).get('rate_hz')} Hz",
        *_source_lines(run, spec),
        f"  written by  diffobs {prov.get('diffobs_version', '?')} "
        f"(commit {prov.get('git_commit', '?')[:12]}) on {prov.get('created', '?')}",
        "  channels",
    ]
    lines += [f"    {topic:22} {count:>9} messages" for topic, count in sorted(run.counts.items())]
    metrics = summary.get("metrics", {})
    if metrics:
        lines.append(f"  {'signal':12} {'initial':>11} {'final':>11} {'peak |.|':>11} {'RMS':>11}")
        for name, m in metrics.items():
            lines.append(
                f"  {name:12} {m['initial']:>11.4g} {m['final']:>11.4g} "
                f"{m['peak']:>11.4g} {m['rms']:>11.4g}"
            )
    return "\n".join(lines)


def describe_mcap(path: Path) -> str:
    """What any MCAP file holds, as ``mcap info`` tells it: its library and profile, the
    message count and time range, each channel (topic, schema, encoding, messages), the
    metadata records and the attachments."""
    contents, note = read_mcap(Path(path), keep_order=True)
    times = [log_time for _, _, log_time, _, _ in contents.ordered]
    header = contents.header
    lines = [
        f"library:  {header.library if header else '?'}",
        f"profile:  {header.profile if header else '?'}",
        f"messages: {len(times)}",
    ]
    if times:
        start, end = min(times), max(times)
        lines.append(f"start:    {start / 1e9:.9f}   end: {end / 1e9:.9f}")
        lines.append(f"duration: {(end - start) / 1e9:.9g} s")
    lines.append(f"channels ({len(contents.channels)}):")
    for channel_id, channel in sorted(contents.channels.items()):
        schema = contents.schemas.get(channel.schema_id)
        name = f"{schema.name} [{schema.encoding}]" if schema else "no schema"
        count = len(contents.messages.get(channel_id, []))
        lines.append(
            f"  ({channel_id}) {channel.topic}  {count} msgs  {name}  [{channel.message_encoding}]"
        )
    lines.append(f"metadata: {', '.join(contents.metadata) or 'none'}")
    lines.append(f"attachments: {', '.join(a.name for a in contents.attachments) or 'none'}")
    if note:
        lines.append(note)
    return "\n".join(lines)


def _source_lines(run: RunFile, spec: dict) -> list[str]:
    """What drove the observer: the simulated controller and noise, or a recording."""
    if not run.is_estimate:
        return [
            f"  controller  {spec.get('controller', {}).get('kind')}, noise "
            f"{spec.get('noise', {}).get('kind')}"
        ]
    e = run.estimate
    truth = e.get("truth") or {}
    return [
        f"  estimate    observer {spec.get('observer', {}).get('kind')} over "
        f"{e.get('recording')} (sha256 {str(e.get('sha256'))[:12]})",
        f"  inputs      pose {e.get('pose', {}).get('topic')} ({e.get('pose', {}).get('time')} "
        f"time), torques {e.get('torques', {}).get('topic')} "
        f"({e.get('torques', {}).get('time')} time), truth {truth.get('topic', 'none')}",
    ]
