"""Run every planned run of an experiment in parallel and write its index.

Runs go to ``OUT_DIR/<spec name>/<stem>.mcap`` across a process pool (one worker per core);
results are collected by plan order, so the index and the exit code do not depend on which
run finishes first. ``index.json`` and ``index.csv`` hold one row per run: its overrides,
status, metrics and checks.
"""

from __future__ import annotations

import csv
import io
import json
import multiprocessing
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from .experiment import Experiment, PlannedRun
from .run import run_spec

Report = Callable[[int, int, dict], None]  # (runs done, runs in all, the finished run's row)


@dataclass(frozen=True)
class BatchResult:
    folder: Path
    rows: list[dict]

    @property
    def failed(self) -> list[dict]:
        return [r for r in self.rows if r["status"] != "ok" or not r["checks_passed"]]

    @property
    def exit_code(self) -> int:
        return 1 if self.failed else 0


def workers_for(n_runs: int) -> int:
    return max(1, min(n_runs, os.cpu_count() or 1))


def run_experiment(
    experiment: Experiment,
    out_dir: Path,
    *,
    workers: int | None = None,
    report: Report | None = None,
    command: list[str] | None = None,
) -> BatchResult:
    """Simulate every run of ``experiment`` into ``out_dir/<name>/`` and write the index."""
    folder = Path(out_dir) / experiment.name
    folder.mkdir(parents=True, exist_ok=True)
    planned = list(experiment.runs)
    rows: list[dict | None] = [None] * len(planned)
    workers = workers or workers_for(len(planned))
    done = 0
    if workers == 1:
        for i, run in enumerate(planned):
            rows[i] = run_planned(run, str(folder), command)
            done += 1
            if report:
                report(done, len(planned), rows[i])
    else:
        context = multiprocessing.get_context("fork")
        with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            futures = {
                pool.submit(run_planned, run, str(folder), command): i
                for i, run in enumerate(planned)
            }
            for future in as_completed(futures):
                rows[futures[future]] = future.result()
                done += 1
                if report:
                    report(done, len(planned), rows[futures[future]])
    finished = [row for row in rows if row is not None]
    write_index(folder, experiment, finished)
    return BatchResult(folder, finished)


def run_planned(run: PlannedRun, folder: str, command: list[str] | None) -> dict:
    """One run in a worker; returns its index row (plain data, so it crosses processes)."""
    result = run_spec(
        run.loaded, Path(folder) / f"{run.stem}.mcap", variant=run.variant, command=command
    )
    return index_row(run, result.path.name, result.summary)


def index_row(run: PlannedRun, file: str, summary: dict) -> dict:
    checks = summary.get("checks", [])
    return {
        "file": file,
        "variant": run.variant,
        "overrides": run.overrides,
        "status": summary["status"],
        "t_end": summary["t_end"],
        "checks_passed": all(c["passed"] for c in checks),
        "checks": checks,
        "metrics": summary.get("metrics", {}),
    }


def write_index(folder: Path, experiment: Experiment, rows: Sequence[dict]) -> None:
    """``index.json`` (everything) and ``index.csv`` (one flat row per run), each atomically."""
    document = {
        "spec": experiment.name,
        "file": experiment.base.path.name,
        "seed": experiment.base.spec.seed,
        "runs": list(rows),
    }
    _atomic_write(folder / "index.json", json.dumps(document, indent=2, allow_nan=False) + "\n")
    _atomic_write(folder / "index.csv", index_csv(rows))


def index_csv(rows: Sequence[dict]) -> str:
    keys = list(dict.fromkeys(k for row in rows for k in row["overrides"]))
    signals = list(dict.fromkeys(s for row in rows for s in row["metrics"]))
    header = ["file", "variant", *keys, "status", "t_end"]
    header += [f"{s}_{m}" for s in signals for m in ("final", "peak", "rms")]
    header += ["checks_passed", "checks_failed"]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        metrics = row["metrics"]
        failed = [c["name"] for c in row["checks"] if not c["passed"]]
        writer.writerow(
            [
                row["file"],
                row["variant"],
                *(row["overrides"].get(k, "") for k in keys),
                row["status"],
                repr(row["t_end"]),
                *(
                    repr(metrics[s][m]) if s in metrics else ""
                    for s in signals
                    for m in ("final", "peak", "rms")
                ),
                f"{len(row['checks']) - len(failed)}/{len(row['checks'])}",
                "; ".join(failed),
            ]
        )
    return buffer.getvalue()


def _atomic_write(path: Path, text: str) -> None:
    part = path.with_name(path.name + ".part")
    part.write_text(text, encoding="utf-8")
    os.replace(part, path)
