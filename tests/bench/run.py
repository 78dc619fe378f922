"""Run the kernel benchmarks and print their table: ``python tests/bench/run.py [--json FILE]``
(or ``python -m tests.bench.run``) from the repository root, with diffobs installed.

Ratios are measured in one process, so they travel between machines better than the
absolute times printed beside them; the machine (and its load when the run started) is
printed with them. ``--quick`` shortens every run for a smoke test of the bench itself.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # bench_kernel, however run

import bench_kernel as bench  # noqa: E402
import bench_pipeline as pipeline  # noqa: E402
import bench_writer as writer  # noqa: E402

# The noise-free run is smooth enough for a 10× longer step to stay within the bound (RK4's
# error grows as dt⁴: 4e-12 at 1e-4, measured): the kernel beside LSODA at a like accuracy.
COARSE_DT = 1e-3
PLAIN_DURATION = 0.5  # s of the plain-Python comparison (tests/core/test_kernel_builds.py's)


def _ratio(value: float | None) -> str:
    return "n/a" if value is None else f"{value:,.1f}×"


def _load(value: float | None) -> str:
    return "unknown" if value is None else f"{value:.2f}"


def _lsoda_note(lsoda: dict) -> str:
    if lsoda["rtol"] is None:
        return f"no rtol in {bench.RTOLS[0]:g}…{bench.RTOLS[-1]:g} reached {bench.BOUND:g}"
    return (
        f"rtol {lsoda['rtol']:g}, atol {lsoda['atol']:g}: max error {lsoda['max_error']:.1e}"
        f" ({lsoda['worst_signal']}), {lsoda['seconds']:.3f} s"
    )


def _kernel_note(kernel: dict) -> str:
    return f"{kernel['seconds'] * 1e3:.1f} ms, max error {kernel['max_error']:.1e}"


def run(quick: bool, repeats: int) -> dict:
    duration = 1.0 if quick else None  # None: the spec's own 20 s
    spec = bench.open_loop(duration)
    results = {
        "machine": bench.machine(),
        "scenario": {
            "spec": bench.SPEC.name,
            "duration": spec.duration,
            "dt": spec.integrator.dt,
            "log_rate_hz": spec.log.rate_hz,
            "bound": bench.BOUND,
            "compared": list(bench.COMPARED),
        },
        "noisy": bench.compare_with_lsoda(spec, repeats),
        "noise_free": bench.compare_with_lsoda(
            bench.open_loop(duration, noise=False),
            repeats,
            coarse=bench.open_loop(duration, noise=False, dt=COARSE_DT),
        ),
        "plain": bench.time_plain(bench.open_loop(0.1 if quick else PLAIN_DURATION), repeats),
        "writer": writer.bench_writer(1 if quick else 3),
        "pipeline": pipeline.run_all(quick),
    }
    return results


def table(results: dict) -> str:
    m, s = results["machine"], results["scenario"]
    noisy, free, plain = results["noisy"], results["noise_free"], results["plain"]
    steps = noisy["kernel"]["steps"]
    rows = [
        (
            "kernel µs per RK4 step, paper's noise",
            f"{noisy['kernel']['us_per_step']:.3f}",
            _kernel_note(noisy["kernel"]),
        ),
        (
            "kernel µs per RK4 step, noise-free",
            f"{free['kernel']['us_per_step']:.3f}",
            _kernel_note(free["kernel"]),
        ),
        (
            "simulate_arrays µs per step, paper's noise",
            f"{noisy['kernel']['simulate_arrays_us_per_step']:.3f}",
            "the kernel plus simulate.py's blocks and the noise draws",
        ),
        (
            "LSODA time / kernel time, paper's noise",
            _ratio(noisy["ratio"]),
            _lsoda_note(noisy["lsoda"]) + "; restarted at each of the 1 kHz draws",
        ),
        ("LSODA time / kernel time, noise-free", _ratio(free["ratio"]), _lsoda_note(free["lsoda"])),
        (
            f"LSODA time / kernel time at dt {free['coarse']['dt']:g}, noise-free",
            _ratio(free["coarse_ratio"]),
            _kernel_note(free["coarse"]),
        ),
        (
            f"plain Python / compiled, {plain['duration']:g} s run",
            _ratio(plain["ratio"]),
            f"{plain['plain_seconds']:.2f} s against {plain['compiled_seconds'] * 1e3:.2f} ms"
            f" ({plain['plain_us_per_step']:.1f} µs per step)",
        ),
    ]
    w = results["writer"]
    rows.append(
        (
            "MCAP writing: mcap Writer / FastRunWriter",
            f"{w['mcap_writer'] / w['fast_run_writer']:.1f}×",
            f"{w['mcap_writer'] * 1e3:.0f} ms against {w['fast_run_writer'] * 1e3:.0f} ms for "
            f"{int(w['messages']):,} messages of {w['mean_message_bytes']:.0f} B (same bytes)",
        )
    )
    rows += pipeline.rows(results["pipeline"])
    width = max(len(r[0]) for r in rows)
    value_width = max(len(r[1]) for r in rows)
    lines = [
        f"diffobs kernel benchmark: {s['spec']}, {s['duration']:g} s at dt {s['dt']:g}"
        f" ({steps:,} RK4 steps), signals logged at {s['log_rate_hz']:g} Hz",
        f"machine: {m['cpu']}, {m['cores']} cores, load {_load(m['load_average_1min'])} at"
        f" start; Python {m['python']}, numpy {m['numpy']}, numba {m['numba']}, scipy {m['scipy']}",
        f"errors: max |Δ| over {', '.join(s['compared'])} against DOP853 at rtol"
        f" {bench.REF_RTOL:g}; LSODA at the loosest rtol reaching {s['bound']:g};"
        f" best of the repeats",
        "",
        f"{'':{width}}  {'value':>{value_width}}  measured",
    ]
    lines += [f"{name:{width}}  {value:>{value_width}}  {note}" for name, value, note in rows]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", metavar="FILE", type=Path, help="also write the numbers here")
    parser.add_argument("--repeats", type=int, default=5, help="best of this many (default 5)")
    parser.add_argument("--quick", action="store_true", help="1 s runs: a smoke test")
    args = parser.parse_args(argv)
    results = run(args.quick, max(args.repeats, 1))
    print(table(results))
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")
        print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
