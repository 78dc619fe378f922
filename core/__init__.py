"""diffobs.core: the simulation library (no click, no matplotlib).

What the other packages may use is re-exported here, imported on first use (PEP 562): a
report needs ``InputFileError`` and ``UNITS``, not numba or pydantic, and ``import
diffobs.core.errors`` runs this file first.
"""

from __future__ import annotations

import importlib

# ``timing`` is both a submodule and the function exported here: importing the submodule sets
# the package attribute to the module, so the function is bound now (the module is light).
from .timing import Timing as Timing
from .timing import timing as timing

_EXPORTS = {
    "BatchResult": "batch",
    "run_experiment": "batch",
    "DiffobsError": "errors",
    "InputFileError": "errors",
    "SpecError": "errors",
    "example_path": "examples",
    "examples_dir": "examples",
    "list_examples": "examples",
    "Experiment": "experiment",
    "PlannedRun": "experiment",
    "load_experiment": "experiment",
    "run_monte_carlo": "montecarlo",
    "RunResult": "run",
    "has_target": "run",
    "run_spec": "run",
    "topics_of": "run",
    "spec_json_schema": "schema",
    "CHANNELS": "signals",
    "COL": "signals",
    "COLUMNS": "signals",
    "ERROR_SIGNALS": "signals",
    "REGULATION_SIGNALS": "signals",
    "UNITS": "signals",
    "Simulation": "simulate",
    "simulate_arrays": "simulate",
    "LoadedSpec": "spec_load",
    "load_spec": "spec_load",
    "Spec": "spec_model",
}

__all__ = sorted([*_EXPORTS, "Timing", "timing"])


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
