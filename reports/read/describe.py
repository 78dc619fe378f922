"""The text ``diffobs info`` prints for a run (or a Monte Carlo statistics file)."""

from __future__ import annotations

import json
from datetime import UTC, datetime
from pathlib import Path

from diffobs.core import (
    FLAGS,
    TRUTH_TYPES,
    WHAT,
    InputFileError,
    candidates,
    default_topics,
    feedable,
    open_recording,
    read_topics,
)

from .runfile import RunFile


def monte_carlo_plan(run: RunFile) -> str | None:
    """For a Monte Carlo statistics file, e.g. ``6 runs, 0 failed; varied observer.a1 ~
    uniform [5, 9]`` (from its summary and the ``monte_carlo`` entry of its spec record);
    None for a single run."""
    if run.summary.get("kind") != "monte-carlo" and "monte_carlo" not in run.spec_record:
        return None
    text = f"{run.summary.get('runs', '?')} runs, {run.summary.get('failed_runs', '?')} failed"
    draws = [f"{key} ~ {draw}" for key, draw in varied_draws(run).items()]
    return text + (f"; varied {', '.join(draws)}" if draws else "")


def varied_draws(run: RunFile) -> dict[str, str]:
    """A Monte Carlo file's varied keys and how each was drawn, in file order:
    ``{"observer.a1": "uniform [5, 9]"}``; empty for a single run."""
    try:
        vary = json.loads(run.spec_record.get("monte_carlo", "{}")).get("vary") or {}
    except (ValueError, AttributeError):
        return {}
    out = {}
    for key, draw in vary.items():
        kind, values = next(((k, v) for k, v in draw.items() if v is not None), ("?", []))
        out[key] = f"{kind} [{', '.join(f'{x:g}' for x in values)}]"
    return out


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


def describe_recording(path: Path) -> str:
    """What any recording holds, as ``ros2 bag info`` tells it (its form, files, size,
    storage, duration, start and end, each topic with its type, count, rate and encoding;
    the MCAP header's library and profile, its metadata and attachments), and which topics
    ``diffobs estimate`` would take for the pose, the torques and the truth, or why none
    fits. Nothing is decoded: the counts come from the indexes where the file has them."""
    with open_recording(path, wanted=lambda *_: False) as rec:
        bag = rec.bag
        spans = [span for part in bag.parts if (span := part.time_range()) is not None]
        start = min(s for s, _ in spans) if spans else None
        end = max(e for _, e in spans) if spans else None
        duration = (end - start) / 1e9 if spans else 0.0
        size = sum(f.stat().st_size for f in bag.files)
        counts: dict[str, int] = {}
        for part in bag.parts:
            for name, c in part.connections.items():
                counts[name] = counts.get(name, 0) + (c.count or 0)
        lines = [
            f"{path} ({bag.form})",
            f"  files       {', '.join(f.name for f in bag.files)} ({len(bag.files)})",
            f"  size        {_size(size)}",
            f"  storage     {bag.storage}, compression {bag.compression}",
        ]
        first = bag.parts[0]
        if bag.storage == "mcap":
            lines.append(
                f"  written by  {first.library or '?'} (profile {first.profile or 'none'})"
            )
        lines.append(f"  duration    {duration:.9g} s")
        if start is not None:
            lines.append(f"  start       {_when(start)}")
            lines.append(f"  end         {_when(end)}")
        lines.append(f"  messages    {sum(counts.values())}")
        lines.append(f"  topics      ({len(rec.topics)})")
        types = {
            name: next(p.connections[name].type for p in bag.parts if name in p.connections)
            or "no schema"
            for name in rec.topics
        }
        width = max((len(t) for t in rec.topics), default=0)
        type_width = max((len(t) for t in types.values()), default=0)
        for name, topic in rec.topics.items():
            rate = f"{counts[name] / duration:.4g} Hz" if duration > 0 else "-"
            lines.append(
                f"    {name:{width}}  {types[name]:{type_width}}  {counts[name]:>9} msgs  "
                f"{rate:>10}  [{topic.encoding}]"
            )
        metadata = [name for part in bag.parts for name in part.metadata]
        if bag.storage == "mcap":
            lines.append(f"  metadata    {', '.join(dict.fromkeys(metadata)) or 'none'}")
            attachments = [a.name for part in bag.parts for a in part.attachments]
            lines.append(f"  attachments {', '.join(attachments) or 'none'}")
        if rec.truncated:
            lines.append(f"  file        {rec.truncated}")
        lines += _estimate_lines(rec)
    return "\n".join(lines)


def _estimate_lines(rec) -> list[str]:
    """Which topics ``diffobs estimate`` would take by default, or why it needs flags; then
    which shipped estimators the recording can feed, from which topics, and why not."""
    lines = ["  estimate would take"]
    try:
        found = candidates(rec)
    except InputFileError as exc:  # a JointState that does not decode
        return [*lines, f"    none: {exc.reason}"]
    for kind, flag in FLAGS.items():
        name, topics = kind.replace("_", " "), found[kind]
        if len(topics) == 1:
            lines.append(f"    {name:12} {topics[0]} ({rec.topics[topics[0]].type})")
        elif topics:
            lines.append(f"    {name:12} none: several could ({', '.join(topics)}); give {flag}")
        elif kind in ("pose", "torques"):
            lines.append(f"    {name:12} none: no topic of a type that gives {WHAT[kind]}")
    truth = [t.name for t in rec.topics.values() if t.type in TRUTH_TYPES]
    default_truth = default_topics(rec, pose=False, effort=False)[2] if rec.is_diffobs_run else None
    if default_truth:
        lines.append(f"    {'truth':12} {default_truth}")
    elif truth:
        lines.append(f"    {'truth':12} none unless --truth names one of {', '.join(truth)}")
    else:
        lines.append(f"    {'truth':12} none (no {', '.join(TRUTH_TYPES)} topic)")
    can, cannot = feedable(found)
    lines.append("  can feed")
    lines += [f"    {phrase}" for phrase in can] or ["    no shipped estimator"]
    if cannot:
        lines.append("  cannot feed")
        lines += [f"    {phrase}" for phrase in cannot]
    return lines


def _size(size: int) -> str:
    for unit in ("B", "KiB", "MiB", "GiB"):
        if size < 1024 or unit == "GiB":
            return f"{size:.4g} {unit}" if unit != "B" else f"{size} B"
        size /= 1024
    return f"{size} B"


def _when(ns: int) -> str:
    stamp = datetime.fromtimestamp(ns // 1_000_000_000, tz=UTC).strftime("%Y-%m-%d %H:%M:%S")
    return f"{stamp}.{ns % 1_000_000_000:09d} UTC ({ns // 1_000_000_000}.{ns % 1_000_000_000:09d})"


def _source_lines(run: RunFile, spec: dict) -> list[str]:
    """What drove the observer: the simulated controller and noise, or a recording."""
    if not run.is_estimate:
        return [
            f"  controller  {spec.get('controller', {}).get('kind')}, noise "
            f"{spec.get('noise', {}).get('kind')}"
        ]
    e = run.estimate
    return [
        f"  estimate    observer {spec.get('observer', {}).get('kind')} over "
        f"{e.get('recording')} (sha256 {str(e.get('sha256'))[:12]})",
        f"  inputs      {read_topics(e)}",
    ]
