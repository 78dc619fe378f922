"""Small multiples placed by hand (reports/compare/cell_grid.py), checked on the drawn figure: no
cell's texts (tick labels, offset text, title, y label) run into another cell's or past
the figure, each cell is ``CELL_HEIGHT`` tall, and the key and the x label sit clear of
the grid. Boxes from matplotlib's own renderer after drawing, not from the layout's
arithmetic."""

from __future__ import annotations

import itertools

import matplotlib
import numpy as np
import pytest
from diffobs.reports import open_run
from diffobs.reports.compare.cell_grid import _label_width, _text, place_cells
from diffobs.reports.compare.comparison import CELL_HEIGHT
from diffobs.reports.read.runfile import run_label
from diffobs.reports.run_page.figures import FIGURES
from diffobs.reports.style import PAPER_RC
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.text import Text

BY_KEY = {f.key: f for f in FIGURES}


def _drawn(fig: Figure):
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def _apart(boxes) -> list[tuple[int, int]]:
    """Pairs of boxes that overlap by more than half a pixel either way."""
    return [
        (i, j)
        for (i, a), (j, b) in itertools.combinations(enumerate(boxes), 2)
        if min(a.x1, b.x1) - max(a.x0, b.x0) > 0.5 and min(a.y1, b.y1) - max(a.y0, b.y0) > 0.5
    ]


def _inside(box, fig_box) -> bool:
    return (
        box.x0 >= fig_box.x0 - 0.5
        and box.y0 >= fig_box.y0 - 0.5
        and box.x1 <= fig_box.x1 + 0.5
        and box.y1 <= fig_box.y1 + 0.5
    )


@pytest.fixture(scope="module")
def seven(comparisons):
    return [open_run(path) for path in comparisons[7]]


@pytest.mark.parametrize("key", ["fig2_velocity_errors", "figA2_log_errors", "figA1_path"])
def test_cells_of_a_comparison_keep_clear_of_each_other(seven, key):
    names = [run_label(run, seven) for run in seven]
    with matplotlib.rc_context(PAPER_RC):
        fig = BY_KEY[key].build(seven, names)
        renderer = _drawn(fig)
        cells = [ax for ax in fig.axes if ax.get_title()]
        assert len(cells) >= 4  # small multiples, not an overlay
        boxes = [ax.get_tightbbox(renderer) for ax in cells]
        assert _apart(boxes) == []
        fig_box = fig.bbox
        assert all(_inside(box, fig_box) for box in boxes)
        for text in (*fig.legends, fig._supxlabel):
            if text is not None:
                extent = text.get_window_extent(renderer)
                assert _inside(extent, fig_box)
                assert all(_apart([extent, box]) == [] for box in boxes)
        if key != "figA1_path":  # a path's cells keep their data's aspect (equal axes)
            heights = [ax.get_position().height * fig.get_figheight() for ax in cells]
            np.testing.assert_allclose(heights, CELL_HEIGHT, rtol=1e-9)


def test_a_grid_of_awkward_labels_keeps_clear():
    """Long titles in three lines, an offset text (values near 1e-3 at 1e-7 apart), a log
    cell, a missing cell at the end of a row and a y label on every cell."""
    with matplotlib.rc_context(PAPER_RC):
        fig = Figure(figsize=(7.0, 1.0))
        grid = []
        for r in range(2):
            row = []
            for c in range(3 if r else 2):
                ax = fig.add_axes((0, 0, 1, 1))
                t = np.linspace(0, 20, 50)
                if (r, c) == (0, 1):
                    ax.plot(t, 1e-3 + 1e-7 * np.sin(t))
                elif (r, c) == (1, 0):
                    ax.semilogy(t, 10.0 ** (-12 * t / 20))
                else:
                    ax.plot(t, -1234.5 * np.cos(t))
                title = "a-long-variant-name__with.a.sweep=0.001,\nand more\nlines"
                ax.set_title(title, fontsize=7)
                ax.set_ylabel(r"$|\bar v|$ [m/s]")
                row.append(ax)
            grid.append(row)
        legend = fig.legend([ax.lines[0]], ["a key"], loc="upper center", ncols=1)
        place_cells(fig, grid, 0.8, legend, "time [s]")
        renderer = _drawn(fig)
        boxes = [ax.get_tightbbox(renderer) for row in grid for ax in row]
        assert _apart(boxes) == []
        assert all(_inside(box, fig.bbox) for box in boxes)
        assert grid[0][1].yaxis.get_offset_text().get_text()  # the case is exercised


@pytest.mark.parametrize("exponent", [-20, -4, 0, 3])
def test_a_power_of_ten_is_measured_within_a_point_of_mathtext(exponent):
    """The log labels' width without a mathtext parse against mathtext's own measure (at
    100 dpi; the layout measures at 72, whole pixels there being whole points: a point
    either way)."""
    label = rf"$\mathdefault{{10^{{{exponent}}}}}$"
    with matplotlib.rc_context(PAPER_RC):
        fig = Figure()
        renderer = _drawn(fig)
        text = Text(0, 0, label, fontsize=7, figure=fig)
        measured = text.get_window_extent(renderer).width * 72 / fig.dpi
        assert _label_width(label, 7) == pytest.approx(measured, abs=1.0)
        assert _text(label, 7)[0] == pytest.approx(measured, abs=1.0)
