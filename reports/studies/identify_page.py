"""The page of an identification (``diffobs identify --report``): the measured pose against
the one the identified model predicts, the residuals, α's profiles, the table and the
diagnostics, as one self-contained HTML file."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np
from diffobs.core import Identification, identify_diagnostics, identify_rows, write_whole

from ..index.index_links import back_link
from ..run_page.html import inline_svg, page_environment
from ..style import COLUMN_WIDTH, PANEL_HEIGHT, PAPER_RC

POINTS = 3000  # samples drawn per trace at most (every k-th)
POSE_AXES = (("x", "m"), ("y", "m"), ("θ", "rad"))


def figures(result: Identification) -> list[tuple[str, str]]:
    """(caption, SVG) of the pose, residual and profile figures."""
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    log = result.log
    stride = max(1, len(log.pose) // POINTS)
    t = log.pose_t[::stride]
    predicted = log.at_samples(result.states[:, :3])[::stride]
    measured = log.pose[::stride]
    residual = (log.pose - log.at_samples(result.states[:, :3]))[::stride]
    out = []
    with matplotlib.rc_context({**PAPER_RC, "svg.hashsalt": "diffobs-identify"}):
        fig, axes = plt.subplots(3, 1, sharex=True, figsize=(2 * COLUMN_WIDTH, 3 * PANEL_HEIGHT))
        for k, (ax, (name, unit)) in enumerate(zip(axes, POSE_AXES, strict=True)):
            ax.plot(t, measured[:, k], color="#999999", lw=0.5, label="measured")
            ax.plot(t, predicted[:, k], color="#0072B2", label="predicted (identified model)")
            ax.set_ylabel(f"{name} [{unit}]")
        axes[0].legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2)
        axes[-1].set_xlabel("t [s]")
        out.append(("The measured pose and the pose the identified model predicts from the "
                    "torques alone (output error).", inline_svg(fig)))  # fmt: skip
        fig, axes = plt.subplots(3, 1, sharex=True, figsize=(2 * COLUMN_WIDTH, 3 * PANEL_HEIGHT))
        for k, (ax, (name, unit)) in enumerate(zip(axes, POSE_AXES, strict=True)):
            ax.plot(t, residual[:, k], color="#D55E00", lw=0.4)
            for sign in (-2, 2):
                ax.axhline(sign * log.sigma[k], color="#000000", lw=0.6, ls="--")
            ax.set_ylabel(f"{name} − {name}̂ [{unit}]")
        axes[-1].set_xlabel("t [s]")
        out.append(("The residuals, measured − predicted, with ±2σ of the pose noise (dashed): "
                    "a trend or a period left in them is a model error.",
                    inline_svg(fig)))  # fmt: skip
        if result.profiles:
            fig, axes = plt.subplots(1, len(result.profiles), figsize=(2 * COLUMN_WIDTH, 1.6))
            for ax, prof in zip(np.atleast_1d(axes), result.profiles, strict=True):
                a, d = np.array(prof.points).T
                alpha = np.exp(a)
                ax.plot(alpha, d, "o-", ms=2.5, color="#009E73")
                ax.axhline(3.84, color="#000000", lw=0.6, ls="--")
                for end in (prof.low, prof.high):
                    if end is not None:
                        ax.axvline(end, color="#000000", lw=0.6, ls=":")
                if alpha.max() > 10 * alpha.min():  # a wide search: in equal ratios
                    ax.set_xscale("log")
                ax.set_xlabel(prof.name.replace("ln_alpha", "α") + " [held]")
                ax.set_ylabel(r"$\Delta S/\chi^2_r$")
            out.append(("α's profiles: ΔS with α held and the rest refitted; the 95 % interval "
                        "(dotted) is where ΔS < 3.84 (dashed).", inline_svg(fig)))  # fmt: skip
    return out


def render_identify(result: Identification, out: Path, title: str) -> Path:
    """Write the page to ``out`` whole (a temporary file, renamed)."""
    rows = [
        {"key": key, "status": status, "value": shown, "note": note}
        for key, status, shown, note in identify_rows(result)
    ]
    html = (
        page_environment()
        .get_template("identify.html")
        .render(
            title=title,
            rows=rows,
            combinations=result.combinations,
            diagnostics=identify_diagnostics(result),
            warnings=result.warnings,
            figures=figures(result),
            back_link=back_link(out),
        )
    )
    write_whole(out, html)
    return out
