"""diffobs.core: the simulation library (no click, no matplotlib).

What the other packages may use is re-exported here, imported on first use (PEP 562): a
report needs ``InputFileError`` and ``UNITS``, not numba or pydantic, and ``import
diffobs.core.errors`` runs this file first.
"""

from __future__ import annotations

import importlib

# ``timing`` is both a submodule and the function exported here: importing the submodule sets
# the package attribute to the module, so the function is bound now (the module is light).
from .sim.timing import Timing as Timing
from .sim.timing import timing as timing

_EXPORTS = {
    "position_rms": "runs.prediction",
    "SMOOTHED_TOPIC": "signals",
    "Tuning": "tune.search",
    "LIKELIHOOD": "tune.search",
    "run_tune": "tune.search",
    "tune_table": "tune.text",
    "write_tuned": "tune.text",
    "run_experiment": "orchestrate",
    "outcome_counts": "runs.batch",
    "row_outcome": "runs.batch",
    "DiffobsError": "errors",
    "InputFileError": "errors",
    "SpecError": "errors",
    "ExpFit": "runs.fit",
    "fit_exponential": "runs.fit",
    "late_rms": "runs.merit",
    "second_half": "runs.merit",
    "settling_time": "runs.merit",
    "example_path": "spec.examples",
    "list_examples": "spec.examples",
    "Experiment": "spec.experiment",
    "load_experiment": "spec.experiment",
    "run_monte_carlo": "runs.montecarlo",
    "run_tradeoff": "runs.tradeoff",
    "TradeoffStopped": "runs.tradeoff",
    "run_in_memory": "runs.in_memory",
    "run_spec": "runs.run",
    "topics_of": "runs.channels",
    "file_topics": "runs.channels",
    "listed_runs": "runs.folder",
    "spec_json_schema": "spec.schema",
    "CHANNELS": "signals",
    "SENSOR_TOPICS": "signals",
    "COL": "signals",
    "COLUMNS": "signals",
    "ERROR_SIGNALS": "signals",
    "UNITS": "signals",
    "Simulation": "sim.simulate",
    "simulate_arrays": "sim.simulate",
    "LoadedSpec": "spec.load",
    "load_spec": "spec.load",
    "Spec": "spec.model",
    "warm_up": "runs.warm_up",
    "warm_up_all": "runs.warm_up",
    "warm_ups": "runs.warm_up",
    "read_mcap": "record.read",
    "Sources": "estimate.recorded",
    "plan_estimate": "estimate.estimate",
    "run_estimate": "estimate.estimate",
    "warm_up_estimate": "estimate.estimate",
    "cluster_target": "cluster.connect",
    "check_mcap_file": "record.read",
    "metadata_of": "record.scan",
    "file_summary": "record.summary",
    "channel_counts": "record.summary",
    "open_recording": "estimate.recording",
    "default_topics": "estimate.sources",
    "candidates": "estimate.feeds",
    "FLAGS": "estimate.feeds",
    "WHAT": "sim.observers.measurements",
    "read_topics": "estimate.estimate",
    "feedable": "estimate.feeds",
    "TRUTH_TYPES": "estimate.sources",
    "DEFAULT_OBSERVER": "spec.model",
    "OBSERVERS": "sim.observers",
    "observer_of": "sim.observers",
    "observer_colours": "sim.observers",
    "observer_labels": "sim.observers",
    "plan_identify": "identify.plan",
    "warm_up_identify": "identify.trajectory",
    "run_identify": "identify.plan",
    "Identification": "identify.identify",
    "identify_table": "identify.text",
    "identify_diagnostics": "identify.text",
    "identify_rows": "identify.text",
    "write_whole": "runs.frame",
    "run_file": "runs.frame",
}

__all__ = sorted([*_EXPORTS, "Timing", "timing"])
# Rebound when an observer declares fields (signals.declare_fields): read anew each time.
_REBOUND = frozenset({"COLUMNS"})


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    if name not in _REBOUND:
        globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
