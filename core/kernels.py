"""Access to the two builds of :mod:`diffobs.core.kernel`: compiled (numba) and plain Python."""

from __future__ import annotations

import importlib.util
from functools import cache
from types import ModuleType


def compiled_kernel() -> ModuleType:
    """The numba build (compiled on first call, then cached on disk across processes)."""
    from . import kernel

    return kernel


@cache
def plain_kernel() -> ModuleType:
    """The same source executed again without numba: the reference the tests compare with."""
    from . import kernel

    spec = importlib.util.spec_from_file_location("diffobs.core._kernel_plain", kernel.__file__)
    module = importlib.util.module_from_spec(spec)
    module._PLAIN = True
    spec.loader.exec_module(module)
    return module


def compile_needed() -> bool:
    """Whether the next run compiles the kernel: numba has no cache index for ``run_ticks``.

    numba names the index ``kernel.run_ticks-<first line>.py<XY>.nbi`` and keeps it beside the
    source (``__pycache__``) or under ``NUMBA_CACHE_DIR``.
    """
    import os
    import sys
    from pathlib import Path

    from . import kernel

    line = kernel.run_ticks.py_func.__code__.co_firstlineno
    name = f"kernel.run_ticks-{line}.py{sys.version_info.major}{sys.version_info.minor}.nbi"
    override = os.environ.get("NUMBA_CACHE_DIR")
    places = [Path(override)] if override else [Path(kernel.__file__).parent / "__pycache__"]
    return not any(place.is_dir() and any(place.rglob(name)) for place in places)
