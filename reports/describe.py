"""The text ``diffobs info`` prints for a run."""

from __future__ import annotations

from .runfile import RunFile


def describe_run(run: RunFile) -> str:
    spec, prov, summary = run.spec, run.provenance, run.summary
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
        f"  seed        {spec.get('seed')}, dt {spec.get('integrator', {}).get('dt')} s, "
        f"log {spec.get('log', {}).get('rate_hz')} Hz",
        f"  controller  {spec.get('controller', {}).get('kind')}, noise "
        f"{spec.get('noise', {}).get('kind')}",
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
