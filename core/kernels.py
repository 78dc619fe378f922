"""Access to the two builds of :mod:`diffobs.core.kernel`: compiled (numba) and plain Python."""

from __future__ import annotations

import contextlib
import importlib.util
import sys
from collections.abc import Callable
from functools import cache
from types import ModuleType


def compiled_kernel() -> ModuleType:
    """The numba build (compiled on first call, then cached on disk across processes)."""
    _numba_without_blas()
    from . import kernel

    return kernel


def numba_njit():
    """``numba.njit``, numba loaded by :func:`_numba_without_blas` (every compiled module of
    diffobs gets numba here, so whichever loads first keeps scipy out)."""
    _numba_without_blas()
    from numba import njit

    return njit


def compiled_on_first_use(function: Callable) -> Callable[[], Callable]:
    """A getter of ``function`` compiled by numba (``nogil``, cached on disk like the kernel),
    made at the getter's first call: importing the module that holds ``function`` does not
    load numba."""

    @cache
    def compiled() -> Callable:
        return numba_njit()(cache=True, nogil=True, boundscheck=False)(function)

    return compiled


@cache
def _numba_without_blas() -> None:
    """Load numba's array support before scipy is imported, and without it.

    The first compile or cache load in a process makes numba import ``numba.np.arraymath``,
    which probes for BLAS by importing ``scipy.linalg`` (0.16 s of a 1.1 s run here). The
    kernels use no BLAS, so scipy is hidden while that module loads; numba then records that
    it has no BLAS (np.dot and the like would not compile in this process; nothing here uses
    them). A process that has imported scipy already pays nothing more.
    """
    if "scipy" in sys.modules or "numba.np.arraymath" in sys.modules:
        return
    finder = _Hide("scipy")
    sys.meta_path.insert(0, finder)
    try:
        with contextlib.suppress(ImportError):
            import numba.np.arraymath  # noqa: F401
    finally:
        sys.meta_path.remove(finder)


class _Hide:
    """An import finder that makes one package (and its submodules) fail to import."""

    def __init__(self, package: str) -> None:
        self.package = package

    def find_spec(self, name, path=None, target=None):
        if name == self.package or name.startswith(self.package + "."):
            raise ImportError(f"{name} hidden while numba loads")
        return None


@cache
def plain_kernel() -> ModuleType:
    """The same source executed again without numba: the reference the tests compare with."""
    from . import kernel

    spec = importlib.util.spec_from_file_location("diffobs.core._kernel_plain", kernel.__file__)
    module = importlib.util.module_from_spec(spec)
    module._PLAIN = True
    spec.loader.exec_module(module)
    return module


def compile_needed(monte_carlo: bool = False) -> bool:
    """Whether the next run compiles: numba has no cache index for ``kernel.run_ticks``, the
    metrics' pass or the noise's draws (nor, for a Monte Carlo, for the statistics passes of
    ``group_stats``)."""
    from . import kernel, metrics, noise

    functions = [kernel.run_ticks, metrics._accumulate(), noise._fill()]
    if monte_carlo:
        from . import group_stats

        functions += [group_stats._group_pass, group_stats.gather_groups, group_stats.scatter_runs]
    return any(_no_cache_index(function) for function in functions)


def _no_cache_index(dispatcher) -> bool:
    """numba names a function's cache index ``<module>.<function>-<first line>.py<XY>.nbi``
    and keeps it beside the source (``__pycache__``) or under ``NUMBA_CACHE_DIR``."""
    import os
    from pathlib import Path

    code = dispatcher.py_func.__code__
    source = Path(code.co_filename)
    version = f"py{sys.version_info.major}{sys.version_info.minor}"
    name = f"{source.stem}.{dispatcher.py_func.__name__}-{code.co_firstlineno}.{version}.nbi"
    override = os.environ.get("NUMBA_CACHE_DIR")
    places = [Path(override)] if override else [source.parent / "__pycache__"]
    return not any(place.is_dir() and any(place.rglob(name)) for place in places)
