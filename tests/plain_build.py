"""The simulation's plain-Python build: core/sim's modules executed a second time, as a package
of their own, with a ``numba_jit`` whose decorators return the function itself.

The compiled and the plain build come from one source and keep each other honest
(tests/core/sim/test_kernel.py); the plain one also lets a test call a compiled function's
Python body. Modules outside core/sim (signals, the spec) are shared with the real package.
"""

from __future__ import annotations

import importlib
import sys
import types
from functools import cache
from pathlib import Path
from types import ModuleType

import diffobs.core.signals
import diffobs.core.sim
import diffobs.core.spec
import diffobs.core.spec.fields
import diffobs.core.spec.model

PACKAGE = "_diffobs_plain"


def _identity(function):
    return function


def _keep(*args):
    """A decorator factory of numba_jit's (unrolled, by_type) that leaves the function as it is."""
    return _identity


@cache
def _install() -> None:
    sim_dir = Path(diffobs.core.sim.__file__).parent
    root = types.ModuleType(PACKAGE)
    root.__path__ = [str(sim_dir.parent)]
    sim = types.ModuleType(f"{PACKAGE}.sim")
    sim.__path__ = [str(sim_dir)]
    jit = types.ModuleType(f"{PACKAGE}.sim.numba_jit")
    jit.jit = jit.jit_inline = _identity
    jit.unrolled = jit.by_type = _keep
    sys.modules.update(
        {
            PACKAGE: root,
            f"{PACKAGE}.sim": sim,
            f"{PACKAGE}.sim.numba_jit": jit,
            f"{PACKAGE}.signals": diffobs.core.signals,
            f"{PACKAGE}.spec": diffobs.core.spec,
            f"{PACKAGE}.spec.fields": diffobs.core.spec.fields,
            f"{PACKAGE}.spec.model": diffobs.core.spec.model,
        }
    )


def plain(module: str) -> ModuleType:
    """The plain-Python build of ``diffobs.core.sim.<module>`` (``kernel``, ``plant`` …)."""
    _install()
    return importlib.import_module(f"{PACKAGE}.sim.{module}")


def compiled(module: str) -> ModuleType:
    """The numba build of ``diffobs.core.sim.<module>``: the package's own module."""
    return importlib.import_module(f"diffobs.core.sim.{module}")
