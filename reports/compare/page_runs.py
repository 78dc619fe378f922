"""Runs for a comparison page of many: each run's figures' traces taken and thinned, then
its channels let go, one run at a time.

A run's channels are most of what a page holds (a 100 s run at 200 Hz: ≈ 25 MB of JSON and
its arrays), and a comparison draws each line at most ``2·COLUMNS_PX + 2`` points wide
(:func:`~..decimate.minmax_decimate`). So :func:`open_for_page` opens the runs of a
comparison one after the other and :func:`take` keeps of each

- the traces of every comparison panel of :data:`~..run_page.figures.FIGURES` (its key, see
  :func:`~.traces.stored`), each line and band min/max thinned to ``COLUMNS_PX`` columns,
  the points the figure would draw of the whole channel;
- at full rate, the channels the page's tables compute from (:data:`TABLE_CHANNELS`: the
  errors, the regulation errors, a smoother's errors, and the filter's NIS), so every
  number on the page is what it is for the whole run;

and drops the rest (a channel asked for later is read from the file again). A Monte Carlo
statistics file is kept whole (its channels are its
statistics, a page holds few of them).
"""

from __future__ import annotations

import ctypes
import gc
import multiprocessing
import os
import signal as signals
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from diffobs.core import SMOOTHED_TOPIC

from ..decimate import band_decimate, minmax_decimate
from ..read.runfile import RunFile, open_run
from ..run_page.figures import FIGURES
from ..run_page.metrics import is_monte_carlo
from ..style import COLUMNS_PX
from .traces import NOISE_FIELDS, ONE_NOISE, TAKEN, Trace, noise, path, signal

# topic → the fields the page's tables read at full rate (metrics.SIGNALS, the NEES and NIS)
TABLE_CHANNELS: dict[str, tuple[str, ...]] = {
    "/observer/error": ("t", "v_bar", "omega_bar", "theta_bar", "r_v_bar", "nees"),
    "/regulation/error": ("t", "x_err", "y_err", "theta_err"),
    SMOOTHED_TOPIC: ("t", "v_bar", "omega_bar"),
    "/observer/estimate": ("t", "nis"),
}


def open_for_page(paths: Sequence[str | Path]) -> list[RunFile]:
    """The runs of ``paths``; with several (a comparison), each :func:`take`-n as it is
    opened, so no two runs' channels are held at once by one process (with many, one
    process a core opens them)."""
    if len(paths) < 2:
        return [open_run(p) for p in paths]
    workers = min(len(paths), os.cpu_count() or 1)
    if workers < 2 or len(paths) < 2 * workers:
        return [take(open_run(p)) for p in paths]
    # Forked processes read and take the runs (reading is most of it, and each run is its
    # own); what comes back is each run's taken traces and table channels, a few MB.
    context = multiprocessing.get_context("fork")
    with ProcessPoolExecutor(workers, mp_context=context, initializer=_quiet) as pool:
        return list(pool.map(_opened, [Path(p) for p in paths]))


def _opened(path: Path) -> RunFile:
    return take(open_run(path))


def _quiet() -> None:
    """In a worker: Ctrl-C is the parent's to handle."""
    signals.signal(signals.SIGINT, signals.SIG_IGN)


def take(run: RunFile) -> RunFile:
    """``run`` holding its comparison traces, thinned, and its table channels; its other
    channels dropped (see the module's docstring). Returns ``run`` itself."""
    if is_monte_carlo(run):
        return run
    held = {}
    for function in _trace_functions(run):
        held[function.key] = [thinned(trace) for trace in function.compute(run)]
    kept = {}
    for topic, fields in TABLE_CHANNELS.items():
        if run.has(topic):
            data = run.signals(topic)
            kept[topic] = {f: data[f] for f in fields if f in data}
    run._cache.clear()  # a channel asked for again is read from the file once more
    run._cache.update(kept)
    messages = vars(run).get("_raw")
    if messages:  # the file's messages, if something read them
        messages.clear()
    setattr(run, TAKEN, held)
    _give_back()
    return run


def _give_back() -> None:
    """Free the run's channels and return their memory to the system (glibc keeps freed
    small blocks in its arenas otherwise); the trim is a no-op without glibc."""
    gc.collect(1)  # the young cycles: a run's reader and its parse (a full pass costs more)
    try:
        ctypes.CDLL(None).malloc_trim(0)
    except (OSError, AttributeError):
        pass


def thinned(trace: Trace) -> Trace:
    """``trace`` with the points of :func:`~..decimate.minmax_decimate` (a band: of
    :func:`~..decimate.band_decimate`) at ``COLUMNS_PX`` columns; markers and bounds whole."""
    if trace.kind in ("line", "envelope") and len(trace.x) > 1:
        return Trace(*minmax_decimate(trace.x, trace.y, COLUMNS_PX), trace.kind)
    if trace.kind == "band":
        t, lo, hi = band_decimate(trace.x, trace.y, trace.hi, COLUMNS_PX)
        return Trace(t, lo, "band", hi)
    return trace


def _trace_functions(run: RunFile) -> Iterable:
    """Every keyed trace function a comparison of ``run`` may draw: those of the panels of
    each figure (and of a signal its |·|, drawn when the runs span decades), every noise
    field's, the path, and whether its noise is one n(t)."""
    seen = {}
    for definition in FIGURES:
        panels = getattr(definition.build, "panels", None)
        for panel in panels([run]) if panels else []:
            key = getattr(panel.traces, "key", ())
            if key:
                seen.setdefault(key, panel.traces)
            if key[:1] == ("signal",) and not key[-1]:  # its |·|, for a panel of decades
                seen.setdefault((*key[:-1], True), signal(key[1], key[2], magnitude=True))
    for function in (noise(None), *(noise(field) for field, _ in NOISE_FIELDS), path, ONE_NOISE):
        seen.setdefault(function.key, function)
    return seen.values()
