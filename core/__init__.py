"""diffobs.core: the simulation library (no click, no matplotlib).

What the other packages may use is re-exported here.
"""

from .batch import BatchResult, run_experiment
from .errors import DiffobsError, InputFileError, SpecError
from .examples import example_path, examples_dir, list_examples
from .experiment import Experiment, PlannedRun, load_experiment
from .montecarlo import run_monte_carlo
from .run import RunResult, has_target, run_spec, topics_of
from .schema import spec_json_schema
from .signals import CHANNELS, COL, COLUMNS, ERROR_SIGNALS, REGULATION_SIGNALS, UNITS
from .simulate import Simulation, simulate_arrays
from .spec_load import LoadedSpec, load_spec
from .spec_model import Spec
from .timing import Timing, timing

__all__ = [
    "CHANNELS",
    "COL",
    "COLUMNS",
    "ERROR_SIGNALS",
    "REGULATION_SIGNALS",
    "UNITS",
    "DiffobsError",
    "InputFileError",
    "SpecError",
    "BatchResult",
    "Experiment",
    "PlannedRun",
    "load_experiment",
    "run_experiment",
    "run_monte_carlo",
    "LoadedSpec",
    "RunResult",
    "Simulation",
    "Spec",
    "Timing",
    "example_path",
    "examples_dir",
    "has_target",
    "list_examples",
    "load_spec",
    "run_spec",
    "simulate_arrays",
    "spec_json_schema",
    "timing",
    "topics_of",
]
