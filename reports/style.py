"""The paper's look: single-column IEEE width, serif text, mathtext symbols."""

from __future__ import annotations

COLUMN_WIDTH = 3.5  # in, IEEE single column
PANEL_HEIGHT = 1.45  # in, one axes
COLUMNS_PX = 1000  # pixel columns a line is decimated to (min/max per column)

PAPER_RC = {
    "font.family": "serif",
    # matplotlib measures text in STIXGeneral (it ships it); a browser draws the page's SVG
    # text in the first of these it has, so the next are fonts with Times' metrics, as
    # STIX has (Windows and macOS have Times New Roman, Linux Liberation Serif): a label
    # drawn in a wider font would run past the edge the layout gave it.
    "font.serif": ["STIXGeneral", "Times New Roman", "Liberation Serif", "Times", "DejaVu Serif"],
    "mathtext.fontset": "stix",
    "font.size": 8,
    "axes.labelsize": 8,
    "axes.titlesize": 8,
    "legend.fontsize": 7,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "axes.linewidth": 0.6,
    "lines.linewidth": 0.9,
    "grid.linewidth": 0.4,
    "grid.alpha": 0.5,
    "axes.grid": True,
    "legend.frameon": False,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.05,  # room for a browser's font, whose boxes differ from STIX's
    "svg.fonttype": "none",  # text stays text in the HTML page (searchable, small)
    "svg.hashsalt": "diffobs",  # stable ids: the same run gives the same SVG
    "pdf.fonttype": 42,
}

# One colour per run in comparisons (colour-blind safe, Okabe-Ito), and per signal.
RUN_COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")
# Past seven runs: Okabe-Ito less black, then Paul Tol's muted scheme with its pale tones
# darkened, then six more; twenty colours that stay apart on white (each small multiple
# names its run as well, so no colour has to carry a run alone).
MANY_COLOURS = (
    *RUN_COLOURS[:6],
    "#332288", "#8C564B", "#44AA99", "#117733", "#999933", "#B8860B", "#CC6677", "#882255",
    "#AA4499", "#661100", "#6699CC", "#E41A1C", "#7F3C8D", "#3969AC",
)  # fmt: skip

# A verdict in a figure's title, as the page's .pass and .fail cells: both above the 4.5:1
# contrast on white that WCAG 2.1 AA asks of normal text (6.8:1 and 8.0:1; the palette's
# orange and sky blue, 2.3:1, would not be), and the title says it in words as well.
PASS_COLOUR = "#17692b"
FAIL_COLOUR = "#a01818"
BAND_GREY = "#c8c8c8"  # a band drawn behind the lines (the ±1.96/√N of a white sequence)

PAGE_BACKGROUND = "#ffffff"  # the page's and the figures' background
AA_CONTRAST = 4.5  # WCAG 2.1 AA: the least contrast ratio of normal text to its background


def luminance(colour: str) -> float:
    """The relative luminance of ``colour`` ("#rrggbb"), WCAG 2.1's formula."""
    channels = [int(colour.lstrip("#")[i : i + 2], 16) / 255 for i in (0, 2, 4)]
    linear = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in channels]
    return 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2]


def contrast(foreground: str, background: str = PAGE_BACKGROUND) -> float:
    """WCAG 2.1's contrast ratio (L1 + 0.05) / (L2 + 0.05), the lighter's over the darker's."""
    a, b = sorted((luminance(foreground), luminance(background)), reverse=True)
    return (a + 0.05) / (b + 0.05)


def readable(colour: str, background: str = PAGE_BACKGROUND) -> str:
    """``colour`` itself when text in it has AA contrast on ``background``; else the same hue
    darkened (each channel scaled down alike) just enough to have it: a run's title keeps its
    line's hue and is legible (Okabe-Ito's yellow, sky blue and pink are 2–3:1 on white)."""
    colour = colour.lower()
    if contrast(colour, background) >= AA_CONTRAST:
        return colour
    rgb = [int(colour.lstrip("#")[i : i + 2], 16) for i in (0, 2, 4)]
    for step in range(100, -1, -1):
        darker = "#" + "".join(f"{round(c * step / 100):02x}" for c in rgb)
        if contrast(darker, background) >= AA_CONTRAST:
            return darker
    return "#000000"
