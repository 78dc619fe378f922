"""A plain C99 reference of diffobs' simulation (``reference.c``), built with the machine's C
compiler and called through ctypes. It integrates the same nine-state system with classic RK4
and logs the same 31-column rows as the project's kernel, the straightforward way (libm's
cos, sin and tanh at every evaluation), so the benchmarks can state speed targets as ratios
to it.
"""

from __future__ import annotations

from .build import (
    N_COLUMNS,
    BuildFailed,
    CompilerNotFound,
    Job,
    Params,
    compiler,
    library,
    library_path,
)
from .params import initial_of, params_of
from .run import Batch, ManyResult, batch_of, draws_needed, simulate, simulate_many, time_simulate

__all__ = [
    "Batch",
    "BuildFailed",
    "CompilerNotFound",
    "Job",
    "N_COLUMNS",
    "ManyResult",
    "Params",
    "batch_of",
    "compiler",
    "draws_needed",
    "initial_of",
    "library",
    "library_path",
    "params_of",
    "simulate",
    "simulate_many",
    "time_simulate",
]
