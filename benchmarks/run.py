"""Measure every target of the bench and print one table: ``python benchmarks/run.py
[--quick] [--json FILE]`` from the repository root (``make bench``), diffobs installed.

Each row is a target: the ratio measured, its limit, met or NOT MET, and the two
measurements the ratio came from, each the median of its rounds, the two sides taking turns
within every round. The machine follows (processor, cores, load when the bench started,
compiler, Python, numpy, numba), then the list of targets not met. ``--quick`` shortens
every workload to smoke-test the bench itself; its ratios are not the targets'.

The exit code is 0 when every target was measured, met or not (the bench reports, it does
not judge); 1 when a measurement failed (its row says why, its traceback goes to stderr).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
import traceback
from collections.abc import Callable
from pathlib import Path

if __package__ in (None, ""):  # run as a file: import the package from the repository root
    sys.path[0] = str(Path(__file__).resolve().parents[1])

from benchmarks import (
    bags,
    cluster,
    comparison,
    estimate,
    identify,
    kernel,
    long_read,
    long_run,
    monte_carlo,
    observers,
    pipeline,
    report,
    startup,
)
from benchmarks.machine import lines, machine
from benchmarks.targets import Failure, Target, table

Measurement = Callable[[Path, bool], Target]

# (the target's name if it cannot be measured, its limit, how it is measured), in the
# issue's order: the kernel, a long run, a whole run, a Monte Carlo, a report, memory.
TARGETS: list[tuple[str, float, Measurement]] = [
    ("kernel time per RK4 step / C", kernel.LIMIT, lambda tmp, quick: kernel.measure(quick)),
    ("long run: marginal cost / C", long_run.LIMIT, long_run.measure),
    ("whole run / writing floor", pipeline.RUN_LIMIT, pipeline.run_against_floor),
    ("Monte Carlo / C on every core", monte_carlo.LIMIT, monte_carlo.measure),
    ("report / bare matplotlib", report.LIMIT, report.measure),
    ("peak RSS long / short run", pipeline.MEMORY_LIMIT, pipeline.memory),
    ("diffobs --help / import click", startup.LIMIT, lambda tmp, quick: startup.measure(quick)),
    ("estimate of a log / run of it", estimate.LIMIT, estimate.measure),
    ("Monte Carlo on a local Dask cluster / threads", cluster.LIMIT, cluster.measure),
    ("run with the EKF / with the paper's observer", observers.LIMIT, observers.measure),
    ("estimate over a bag with a camera / without", bags.TIME_LIMIT, bags.measure),
    ("identify of a log / run of it", identify.LIMIT, identify.measure),
    ("peak RSS of info long / short run", long_read.INFO_LIMIT, long_read.info),
    ("peak RSS of report long / short run", long_read.REPORT_LIMIT, long_read.report),
    ("report of a study's runs / of 2", comparison.TIME_LIMIT, comparison.measure),
]


def measure_all(quick: bool) -> list[Target | Failure]:
    """Every target, in :data:`TARGETS` order; a measurement that raises is a Failure."""
    results: list[Target | Failure] = []
    for name, limit, measurement in TARGETS:
        print(f"measuring {name} …", file=sys.stderr, flush=True)
        with tempfile.TemporaryDirectory(prefix="diffobs-bench-") as folder:
            try:
                got = measurement(Path(folder), quick)
                results.extend(got if isinstance(got, list) else [got])
            except Exception as exc:  # reported in the table; the others still run
                traceback.print_exc()
                results.append(Failure(name, f"{type(exc).__name__}: {exc}", limit))
    return results


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", metavar="FILE", type=Path, help="also write the results to FILE")
    parser.add_argument("--quick", action="store_true", help="short workloads: a smoke test")
    args = parser.parse_args(argv)
    where = machine()  # the load before the bench adds its own
    start = time.perf_counter()
    results = measure_all(args.quick)
    seconds = time.perf_counter() - start
    header = "diffobs bench: each target a ratio of two measurements taken in turns, median of"
    header += " their rounds"
    if args.quick:
        header += " (--quick: short workloads, NOT the targets' ratios)"
    print(table(results, [*lines(where), f"bench time: {seconds:.0f} s"], header))
    if args.json:
        document = {
            "quick": args.quick,
            "machine": where,
            "seconds": seconds,
            "targets": [r.as_dict() for r in results],
        }
        args.json.write_text(json.dumps(document, indent=2, ensure_ascii=False) + "\n")
        print(f"\nwrote {args.json}")
    return 1 if any(isinstance(r, Failure) for r in results) else 0


if __name__ == "__main__":
    sys.exit(main())
