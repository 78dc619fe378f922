"""``diffobs report`` against a bare matplotlib script drawing the same figures.

The run is the paper's closed loop (``experiments/paper_closed_loop.yaml``) for 60 s,
without checks. The bare script is what a user would write without diffobs: it reads the
figures' points from an ``.npz`` (the decimated points the report plots) and their
structure from a JSON file (sizes, scales, labels, colours, line styles, legends, texts, the
report's matplotlib style), draws them with pyplot and saves each as SVG. The two whole
commands take turns within each round.
"""

from __future__ import annotations

import json
from pathlib import Path

from .measure import CLOSED_LOOP, DIFFOBS, PYTHON, command, diffobs_run, run, take_turns
from .targets import Side, Target

LIMIT = 1.5  # diffobs report / the bare matplotlib script
DURATION = 60.0  # s of the closed-loop run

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


def describe_figures(mcap: Path, folder: Path) -> tuple[Path, Path]:
    """What the report draws for the run ``mcap``, as the bare script's input: a JSON file of
    the figures' structure and an ``.npz`` of every line's points, both in ``folder``."""
    import matplotlib
    import numpy as np
    from diffobs.reports.read.runfile import open_run, run_label
    from diffobs.reports.run_page.figure_set import figures_for
    from diffobs.reports.style import PAPER_RC

    run_file = open_run(mcap)
    figures, arrays = [], {}
    for f, definition in enumerate(figures_for([run_file])):
        with matplotlib.rc_context(PAPER_RC):
            fig = definition.build([run_file], [run_label(run_file, [run_file])])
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
    described, points = folder / "figures.json", folder / "figures.npz"
    described.write_text(json.dumps({"rc": rc, "figures": figures}), encoding="utf-8")
    np.savez(points, **arrays)
    return described, points


def measure(tmp: Path, quick: bool, rounds: int = 5) -> Target:
    """The report of a 60 s closed-loop run (10 s with ``quick``) / the bare script."""
    duration = 10.0 if quick else DURATION
    mcap = tmp / "closed-loop.mcap"
    run(diffobs_run(CLOSED_LOOP, mcap, [f"duration={duration:g}", "checks=[]"]))
    described, points = describe_figures(mcap, tmp)
    script = tmp / "bare.py"
    script.write_text(BARE_SCRIPT, encoding="utf-8")
    (tmp / "bare").mkdir(exist_ok=True)
    bare = [PYTHON, str(script), str(described), str(points), str(tmp / "bare")]
    report = [DIFFOBS, "report", str(mcap), "-o", str(tmp / "report.html")]
    n_figures = len(json.loads(described.read_text(encoding="utf-8"))["figures"])
    median = take_turns({"report": command(report), "bare": command(bare)}, 1 if quick else rounds)
    return Target(
        f"report of a {duration:g} s closed-loop run / bare matplotlib",
        LIMIT,
        Side("diffobs report", median["report"], "s"),
        Side("bare script", median["bare"], "s"),
        f"the script draws and saves the report's {n_figures} figures from their points",
    )
