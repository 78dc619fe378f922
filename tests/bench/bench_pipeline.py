"""Whole-command benchmarks (subprocesses of the installed `diffobs`): a run against its
writing floor, `--help`, memory of a long against a short run, a 1000-run Monte Carlo, and
a report. Ratios are measured here, in one bench process, on this machine."""

from __future__ import annotations

import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"
DIFFOBS = str(Path(sys.executable).parent / "diffobs")
MC_WALL_MAX, MC_EFFICIENCY_MIN = 3.2, 1.8  # the Monte Carlo's targets [s], [CPU / wall]


def _wall(command: list[str], repeats: int = 3, **kwargs) -> float:
    return _best_of({"command": _runner(command, **kwargs)}, repeats)["command"]


def _runner(command: list[str], **kwargs) -> Callable[[], object]:
    return lambda: subprocess.run(command, check=True, capture_output=True, **kwargs)


def _best_of(timed: dict[str, Callable[[], object]], repeats: int) -> dict[str, float]:
    """The best wall time of each callable over ``repeats`` rounds, the callables taking turns
    within a round: a ratio of two of them then compares times taken minutes apart at most,
    not one phase of this machine's wandering speed against another."""
    best = dict.fromkeys(timed, float("inf"))
    for _ in range(repeats):
        for name, call in timed.items():
            start = time.perf_counter()
            call()
            best[name] = min(best[name], time.perf_counter() - start)
    return best


def run_against_floor(tmp: Path, repeats: int = 3) -> dict:
    """`diffobs run paper_open_loop.yaml` against Python's start-up plus the plain mcap
    writer (zstd) writing the same messages, byte for byte, already encoded."""
    out = tmp / "run.mcap"
    command = [DIFFOBS, "run", str(EXPERIMENTS / "paper_open_loop.yaml"), "-q", "-o", str(out)]
    subprocess.run(command, check=True, capture_output=True)  # warm the numba cache
    with open(out, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        messages = [
            (m.channel_id, m.log_time, m.data)
            for _, _, m in reader.iter_messages(log_time_order=False)
        ]

    def write_plain() -> None:
        with open(tmp / "floor.mcap", "wb") as stream:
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

    times = _best_of(
        {
            "run": _runner(command),
            "startup": _runner([sys.executable, "-c", "import mcap.writer"]),
            "write": write_plain,
        },
        repeats,
    )
    run, startup, write = times["run"], times["startup"], times["write"]
    floor = startup + write
    return {
        "messages": len(messages),
        "run_s": run,
        "startup_s": startup,
        "write_s": write,
        "floor_s": floor,
        "ratio": run / floor,
    }


def help_seconds(repeats: int = 5) -> float:
    return _wall([DIFFOBS, "--help"], repeats)


def peak_rss_kb(command: list[str]) -> int:
    probe = (
        "import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True, "
        "capture_output=True); print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)"
    )
    out = subprocess.run(
        [sys.executable, "-c", probe, *command], check=True, capture_output=True, text=True
    )
    return int(out.stdout.strip())


def memory(tmp: Path) -> dict:
    rss = {}
    for duration in (20, 200):
        rss[duration] = peak_rss_kb(
            [
                DIFFOBS,
                "run",
                str(EXPERIMENTS / "paper_open_loop.yaml"),
                "-q",
                "--set",
                f"duration={duration}",
                "--set",
                "checks=[]",
                "-o",
                str(tmp / f"m{duration}.mcap"),
            ]
        )
    return {"rss_20s_kb": rss[20], "rss_200s_kb": rss[200], "ratio": rss[200] / rss[20]}


def monte_carlo(tmp: Path, runs: int = 1000, repeats: int = 2) -> dict:
    """The whole `diffobs run` of a statistics-only Monte Carlo (best wall of ``repeats``,
    after a 16-run one that loads or compiles the numba caches); CPU is that of the command
    and its workers.

    Also the same command with one run of 10 ms (best of ``repeats``, taking turns with the
    big one): its wall is the fixed cost s of the command (Python's start-up, the imports,
    the kernel's cache load, the files' set-up), work that the cores cannot share. With the
    big one's CPU beyond it, P = CPU − s, two cores at best take s + P/2 at an efficiency
    (s + P)/(s + P/2): the bound that Amdahl's law sets on both targets with the work as it
    is."""

    def prepare(n: int, duration: float = 20.0) -> list[str]:
        """Write the spec of ``n`` runs of ``duration``; its command."""
        spec = tmp / f"mc-{n}.yaml"
        spec.write_text(
            f"extends: {EXPERIMENTS / 'paper_open_loop.yaml'}\nname: mc\nduration: {duration}\n"
            "integrator: {method: rk4, dt: 1.0e-3}\nchecks: []\n"
            f"monte_carlo: {{runs: {n}, keep: 0, vary: {{observer.a1: {{uniform: [5, 9]}}}}}}\n",
            encoding="utf-8",
        )
        return [DIFFOBS, "run", str(spec), "-q", "--out-dir", str(tmp / "mc")]

    many, one = prepare(runs), prepare(1, 0.01)  # each spec written once, before the timing

    def timed(argv: list[str]) -> tuple[float, float]:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run(argv, check=True, capture_output=True)
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)

    subprocess.run(prepare(16), check=True, capture_output=True)
    best, fixed = None, None
    for _ in range(repeats):
        wall, cpu = timed(many)
        if best is None or wall < best["wall_s"]:
            best = {"runs": runs, "wall_s": wall, "cpu_s": cpu, "parallel_efficiency": cpu / wall}
        small = timed(one)
        fixed = small if fixed is None or small[0] < fixed[0] else fixed
    s, parallel = fixed[0], max(best["cpu_s"] - fixed[1], 0.0)
    best["fixed_s"] = s
    best["bound_wall_s"] = s + parallel / 2
    best["bound_efficiency"] = (s + parallel) / (s + parallel / 2)
    best["occupancy"] = parallel / (best["wall_s"] - s) if best["wall_s"] > s else 2.0
    best["fixed_s_max"] = fixed_cost_max(best["occupancy"])
    return best


def fixed_cost_max(c: float, wall_max: float = MC_WALL_MAX, e_min: float = MC_EFFICIENCY_MIN):
    """The largest fixed cost s [s] with which both Monte Carlo targets can hold, if the runs'
    phase keeps c cores busy: then P seconds of CPU beyond s take W = s + P/c, at an
    efficiency E = (s + P)/W. E ≥ e_min needs P ≥ (e_min − 1)·s·c/(c − e_min) and W ≤ wall_max
    needs P ≤ c·(wall_max − s); some P does both iff s ≤ wall_max·(c − e_min)/(c − 1).
    0 if c ≤ e_min (no s will do)."""
    return max(wall_max * (c - e_min) / (c - 1.0), 0.0) if c > 1.0 else 0.0


# The bare script: the same figures drawn from arrays (an .npz of every plotted line) with
# plain matplotlib and saved as SVG, as a user would without diffobs.
BARE_SCRIPT = """
import json, sys
import numpy as np
import matplotlib
matplotlib.use("svg")
import matplotlib.pyplot as plt
spec = json.load(open(sys.argv[1]))
data = np.load(sys.argv[2])
matplotlib.rcParams.update(spec["rc"])
for f, figure in enumerate(spec["figures"]):
    fig, axes = plt.subplots(len(figure["axes"]), 1, figsize=figure["size"], squeeze=False,
                             layout="constrained")
    for a, (ax, axis) in enumerate(zip(axes[:, 0], figure["axes"])):
        for l, line in enumerate(axis["lines"]):
            key = f"{f}_{a}_{l}"
            ax.plot(data[key + "_x"], data[key + "_y"], color=line["color"],
                    linestyle=line["linestyle"], marker=line["marker"], label=line["label"])
        for text in axis["texts"]:
            ax.text(*text["xy"], text["text"], transform=ax.transAxes)
        ax.set_xscale(axis["xscale"]); ax.set_yscale(axis["yscale"])
        ax.set_xlabel(axis["xlabel"]); ax.set_ylabel(axis["ylabel"])
        if axis["aspect"] != "auto":
            ax.set_aspect(axis["aspect"])
        if axis["legend"]:
            ax.legend(loc="best")
    fig.savefig(f"{sys.argv[3]}/{f}.svg", format="svg")
    plt.close(fig)
"""


def _describe_figures(mcap: Path, tmp: Path) -> tuple[Path, Path]:
    """What the report draws for ``mcap``, as the bare script's input: a JSON of the figures'
    structure and an .npz of every line's points (the decimated points the report plots)."""
    import json

    import matplotlib
    import numpy as np
    from diffobs.reports.figure_set import figures_for
    from diffobs.reports.html import run_label
    from diffobs.reports.runfile import open_run
    from diffobs.reports.style import PAPER_RC

    run = open_run(mcap)
    figures, arrays = [], {}
    for f, definition in enumerate(figures_for([run])):
        with matplotlib.rc_context(PAPER_RC):
            fig = definition.build([run], [run_label(run, [run])])
        axes = []
        for a, ax in enumerate(fig.axes):
            lines = []
            for i, line in enumerate(ax.lines):
                arrays[f"{f}_{a}_{i}_x"] = np.asarray(line.get_xdata(), dtype=float)
                arrays[f"{f}_{a}_{i}_y"] = np.asarray(line.get_ydata(), dtype=float)
                lines.append(
                    {
                        "color": matplotlib.colors.to_hex(line.get_color()),
                        "linestyle": line.get_linestyle(),
                        "marker": line.get_marker() or "None",
                        "label": line.get_label(),
                    }
                )
            axes.append(
                {
                    "lines": lines,
                    "texts": [{"xy": [0.02, 0.9], "text": t.get_text()} for t in ax.texts],
                    "xscale": ax.get_xscale(),
                    "yscale": ax.get_yscale(),
                    "xlabel": ax.get_xlabel(),
                    "ylabel": ax.get_ylabel(),
                    "aspect": "auto" if ax.get_aspect() == "auto" else float(ax.get_aspect()),
                    "legend": ax.get_legend() is not None,
                }
            )
        figures.append({"size": [float(x) for x in fig.get_size_inches()], "axes": axes})
    rc = {k: v for k, v in PAPER_RC.items() if not k.startswith("svg.hashsalt")}
    described, points = tmp / "figures.json", tmp / "figures.npz"
    described.write_text(json.dumps({"rc": rc, "figures": figures}), encoding="utf-8")
    np.savez(points, **arrays)
    return described, points


def report_against_matplotlib(tmp: Path, repeats: int = 3) -> dict:
    """`diffobs report` of a 60 s closed-loop run against a bare matplotlib script that draws
    and saves the same figures (same lines, points, sizes, scales, labels, legends, style)."""
    out = tmp / "closed.mcap"
    subprocess.run(
        [
            DIFFOBS,
            "run",
            str(EXPERIMENTS / "paper_closed_loop.yaml"),
            "-q",
            "--set",
            "duration=60",
            "--set",
            "checks=[]",
            "-o",
            str(out),
        ],
        check=True,
    )
    described, points = _describe_figures(out, tmp)
    script = tmp / "bare.py"
    script.write_text(BARE_SCRIPT, encoding="utf-8")
    (tmp / "bare").mkdir(exist_ok=True)
    bare_command = [sys.executable, str(script), str(described), str(points), str(tmp / "bare")]
    times = _best_of(
        {"report": _runner([DIFFOBS, "report", str(out)]), "bare": _runner(bare_command)}, repeats
    )
    report, bare = times["report"], times["bare"]
    return {"report_s": report, "bare_s": bare, "ratio": report / bare}


def run_all(quick: bool = False) -> dict:
    with tempfile.TemporaryDirectory() as folder:
        tmp = Path(folder)
        return {
            "help_s": help_seconds(),
            "run": run_against_floor(tmp, 1 if quick else 5),
            "memory": memory(tmp),
            "monte_carlo": monte_carlo(tmp, 50 if quick else 1000, 1 if quick else 3),
            "report": report_against_matplotlib(tmp, 1 if quick else 5),
        }


def rows(results: dict) -> list[tuple[str, str, str]]:
    r, m, mc, rep = results["run"], results["memory"], results["monte_carlo"], results["report"]
    w, e = MC_WALL_MAX, MC_EFFICIENCY_MIN
    return [
        ("diffobs --help [s]", f"{results['help_s']:.3f}", "target ≤ 0.3"),
        (
            "whole run / writing floor",
            f"{r['ratio']:.2f}×",
            f"run {r['run_s']:.2f} s; floor {r['floor_s']:.2f} s = start-up {r['startup_s']:.2f} + "
            f"plain mcap writer {r['write_s']:.2f} ({r['messages']:,} messages); target ≤ 1.5×",
        ),
        (
            "peak RSS 200 s / 20 s run",
            f"{m['ratio']:.2f}×",
            f"{m['rss_200s_kb'] / 1024:.0f} MB against {m['rss_20s_kb'] / 1024:.0f} MB; "
            "target ≤ 1.2×",
        ),
        (
            f"Monte Carlo {mc['runs']} × 20 s at dt 1e-3 [s]",
            f"{mc['wall_s']:.1f}",
            f"parallel efficiency {mc['parallel_efficiency']:.2f} (CPU / wall); "
            f"target ≤ {w:g} s, ≥ {e:g}",
        ),
        (
            "Monte Carlo of 1 run of 10 ms (the fixed cost s) [s]",
            f"{mc['fixed_s']:.2f}",
            f"with the CPU beyond it P, two cores at best: {mc['bound_wall_s']:.1f} s at "
            f"efficiency {mc['bound_efficiency']:.2f}, (s + P)/(s + P/2); both targets need "
            f"{2 * (e - 1) / (2 - e):g}·s ≤ P ≤ {2 * w:g} − 2·s, "
            f"so s ≤ {fixed_cost_max(2.0):.2f} s",
        ),
        (
            "Monte Carlo runs' phase: cores busy c",
            f"{mc['occupancy']:.2f}",
            f"P / (wall − s); at this c both targets need s ≤ {w:g}·(c − {e:g})/(c − 1) = "
            f"{mc['fixed_s_max']:.2f} s",
        ),
        (
            "report of a 60 s closed-loop run / bare matplotlib",
            f"{rep['ratio']:.2f}×",
            f"report {rep['report_s']:.2f} s; a bare matplotlib script drawing and saving the "
            f"same figures from arrays {rep['bare_s']:.2f} s; target ≤ 1.5×",
        ),
    ]
