"""How a comparison panel is scaled: as magnitudes on a log axis when its runs span
decades, and a small multiple's y axis over its own run (:mod:`.comparison`)."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..read.runfile import RunFile
from .traces import Panel, Trace, signal

DECADES = 10.0  # late RMS of the largest run / the smallest's past which a panel is log |·|


@dataclass
class Group:
    """Runs that draw the same traces in a panel: their indices, the traces, their label."""

    members: list[int]
    traces: list[Trace]
    label: str = ""


def as_magnitudes(
    panel: Panel, groups: list[Group], runs: Sequence[RunFile]
) -> tuple[Panel, list[Group]]:
    """A linear panel whose runs' sizes span more than ``DECADES`` (the late RMS of the
    largest over the smallest's) drawn as |·| on a log axis: on a linear axis the noisiest
    run's scale draws the quieter ones flat on zero. Panels with a band (a Monte Carlo's
    signed 5–95 %) or a path stay as they are."""
    if panel.log or panel.plane or any(t.kind == "band" for g in groups for t in g.traces):
        return panel, groups
    sizes = [late_size(g) for g in groups]
    sizes = [v for v in sizes if v > 0]
    if len(sizes) < 2 or max(sizes) / min(sizes) <= DECADES:
        return panel, groups
    ylabel = re.sub(r"^\$(.+?)\$", r"$|\1|$", panel.ylabel)
    key = getattr(panel.traces, "key", ())
    if key[:1] == ("signal",) and not key[-1]:  # the run's own |·| (kept by a taken run)
        absolute = signal(key[1], key[2], magnitude=True)
        out = [replace(g, traces=absolute(runs[g.members[0]])) for g in groups]
    else:
        out = [replace(g, traces=[_magnitude(t) for t in g.traces]) for g in groups]
    return replace(panel, ylabel=ylabel, log=True), out


def late_size(group: Group) -> float:
    """The RMS of a group's lines over the second half of their time."""
    lines = [t for t in group.traces if t.kind == "line" and len(t.x) > 1]
    if not lines:
        return 0.0
    t, y = np.asarray(lines[0].x, float), np.asarray(lines[0].y, float)
    late = y[t >= (t[0] + t[-1]) / 2]
    return float(np.sqrt(np.mean(late**2))) if len(late) else 0.0


def _magnitude(trace: Trace) -> Trace:
    if trace.kind not in ("line", "envelope", "bound"):
        return trace
    x, y = np.asarray(trace.x), np.abs(np.asarray(trace.y))
    return Trace(x[y > 0], y[y > 0], trace.kind)


def own_limits(ax, group: Group, log: bool, margin: float = 0.05) -> None:
    """A cell's y axis over its own run's values (line, band, envelope, bound), widened by
    ``margin`` of their span (on a log axis, of their decades): the grey context of the
    other runs is cut at the cell's edges, so a quiet run is not drawn flat on the scale of
    the noisiest one."""
    parts = [t.y for t in group.traces if t.kind != "target"]
    parts += [t.hi for t in group.traces if t.hi is not None]
    values = np.concatenate([np.asarray(p, dtype=float) for p in parts]) if parts else np.zeros(0)
    values = values[np.isfinite(values) & ((values > 0) | (not log))]
    if not len(values):
        return
    low, high = float(values.min()), float(values.max())
    if log:
        low, high = np.log10(low), np.log10(high)
    flat = 0.1 if log else max(abs(high) * margin, 1e-12)  # a constant: a band around it
    pad = margin * (high - low) if high > low else flat
    low, high = low - pad, high + pad
    ax.set_ylim(*((10.0**low, 10.0**high) if log else (low, high)))
