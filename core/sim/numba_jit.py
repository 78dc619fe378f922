"""The numba plumbing: the decorators the simulation's compiled functions are made with.

This module imports numba and nothing of diffobs, so the physics modules read like the paper
and only ask it for a decorator. Every compiled function is cached on disk (numba's
``cache=True``: compiled once after an install, then loaded by every process) and releases
the GIL (``nogil``), so a Monte Carlo's threads run in parallel.

``error_model="numpy"`` drops numba's zero-divisor checks, which no division of the kernel
needs: steps_per_draw ≥ 1, the robot's R > 0 (spec), e^{2|x|} + 1 > 1, and r_v ≥ 1 in
z_v = v̄/r_v (eq. 22 from r_v(0) > 1, or held at 1). ``boundscheck`` is off, numba's default.

Two rules for the on-disk cache of the functions made here (:class:`_PackageCache`):

- numba checks a cached function against its own file only, but the kernel's compiled code
  holds the observers', the plant's and the controller's functions too: the cache of a
  function of this folder (core/sim/, at any depth) is checked against every file of it
  (:func:`_folder_stamp`), so editing an observer recompiles the kernel instead of loading
  stale code;
- the cache holds only code for the package's own types: a specialisation for an observer
  registered from elsewhere (a test's, a notebook's) is compiled in memory, for its
  process, and never written, since another process could not read its parameters' class
  back (and an index it cannot read is treated as empty, not as an error).

Two decorators make one Python function serve compiled callers of any specialisation:
:func:`unrolled` (a tuple operation written out for the tuple's length) and
:func:`by_type` (a call resolved by the class of its first argument). Both leave the
Python function as it is, for Python callers.
"""

from __future__ import annotations

import inspect
import os
import pickle
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

from numba import njit
from numba.core import caching
from numba.core.runtime import rtsys
from numba.extending import overload

_FOLDER = Path(__file__).resolve().parent

_OPTIONS: dict[str, Any] = {
    "cache": True,
    "nogil": True,
    "boundscheck": False,
    "error_model": "numpy",
}
_INLINE_OPTIONS: dict[str, Any] = {"nogil": True, "boundscheck": False, "error_model": "numpy"}
_PACKAGE = __name__.rpartition(".")[0].rpartition(".")[0]  # diffobs.core


def jit(function: Callable) -> Callable:
    """Compile a function with diffobs's options (see the module's docstring)."""
    return _cached(njit(**_OPTIONS)(function))


def jit_inline(function: Callable) -> Callable:
    """As :func:`jit`, and inlined by numba into its callers: for the stages of a step, which
    pass the whole parameter tuple (LLVM alone does not inline them)."""
    return _cached(njit(**_OPTIONS, inline="always")(function))


_UNREADABLE = (ImportError, AttributeError, pickle.UnpicklingError, EOFError)


class _PackageCache(caching.FunctionCache):
    """numba's cache of one function, for the package's own types only."""

    def save_overload(self, sig, data):
        if _foreign(sig):
            return
        try:
            super().save_overload(sig, data)
        except _UNREADABLE:  # an index another version wrote: start it anew
            Path(self._cache_file._index_path).unlink(missing_ok=True)
            super().save_overload(sig, data)

    def load_overload(self, sig, target_context):
        if _foreign(sig):
            return None
        try:
            return _load_compiled(self, sig, target_context)
        except _UNREADABLE:
            return None  # an index another version wrote: compile, and write it anew


def _load_compiled(cache: caching.Cache, sig, target_context):
    """The cached machine code of ``sig``, or None, loaded without numba's compiler.

    numba's own ``load_overload`` first refreshes the target context, which imports every
    registry of implementations its compiler could need (linear algebra, random, typed
    containers…; with scipy installed, ``scipy.linalg`` for BLAS): a third of a second of a
    run's start-up, and none of it used by code that is already compiled. Loading needs only
    numba's runtime (NRT) initialised. Should a function have to be compiled after all,
    numba's compiler refreshes the context itself then. If numba's internals differ from
    these (another version), the function is loaded as numba loads it.
    """
    try:
        initialize, load = rtsys.initialize, cache._load_overload
        guard = cache._guard_against_spurious_io_errors
    except AttributeError:
        return caching.Cache.load_overload(cache, sig, target_context)
    initialize(target_context)
    with guard():
        return load(sig, target_context)


def _cached(dispatcher):
    dispatcher._cache = _PackageCache(dispatcher.py_func)
    return dispatcher


def _foreign(sig) -> bool:
    """The signature holds a class from outside the package (an observer's parameters)."""
    stack = list(sig)
    while stack:
        kind = stack.pop()
        cls = getattr(kind, "instance_class", None)
        if cls is not None and not cls.__module__.startswith(_PACKAGE):
            return True
        stack.extend(getattr(kind, "types", None) or ())
    return False


def unrolled(source: Callable[[int], str]):
    """Compile calls of the decorated function ``f(s, ...)`` on a tuple ``s`` of length n as
    the function whose Python source ``source(n)`` gives (named as ``f``): the operation
    written out element by element, so the tuple stays in registers. The decorated function
    itself stays the Python version, for any length."""

    def decorate(function: Callable) -> Callable:
        def written_out(n: int) -> Callable:
            namespace: dict = {}
            exec(source(n), namespace)  # source written by diffobs itself
            return namespace[function.__name__]

        params, first = _parameters(function)
        namespace = {"written_out": written_out}
        exec(  # the signature of diffobs's own function
            f"def typer({params}):\n    return written_out(len({first}))\n", namespace
        )
        _overload_as(function, namespace["typer"])
        return function

    return decorate


def by_type(implementation: Callable[[type, str], Callable]):
    """Compile calls of the decorated function ``f(p, ...)`` as calls of
    ``implementation(type(p), "f")``, a compiled function chosen when the caller is compiled
    by the class of ``p`` (a namedtuple): every caller is specialised per class, and the call
    costs what a direct one would. The decorated function itself stays the Python version
    (which should make the same choice at run time)."""

    def decorate(function: Callable) -> Callable:
        name = function.__name__
        params, first = _parameters(function)
        namespace = {"implementation": implementation}
        exec(  # the signature of diffobs's own function
            f"def typer({params}):\n"
            f"    target = implementation({first}.instance_class, {name!r})\n"
            f"    def call({params}):\n"
            f"        return target({params})\n"
            f"    return call\n",
            namespace,
        )
        _overload_as(function, namespace["typer"])
        return function

    return decorate


def _parameters(function: Callable) -> tuple[str, str]:
    """``function``'s parameters as a Python parameter list, and its first one."""
    names = list(inspect.signature(function).parameters)
    return ", ".join(names), names[0]


def _overload_as(function: Callable, typer: Callable) -> None:
    # numba's stub types jit_options as a TypedDict of its own
    overload(function, inline="always", jit_options=_INLINE_OPTIONS)(typer)  # type: ignore[arg-type]


@cache
def _folder_stamp() -> tuple:
    """(path, mtime, size) of every Python file of this folder, read once per process."""
    files = sorted(_FOLDER.rglob("*.py"))
    return tuple((str(f.relative_to(_FOLDER)), *_stat(f)) for f in files)


def _stat(path: Path) -> tuple[int, int]:
    st = os.stat(path)
    return st.st_mtime_ns, st.st_size


def _folder_stamped(locator: type) -> type:
    """``locator`` for the functions of this folder, its source stamp the whole folder's."""

    class FolderStamped(locator):
        @classmethod
        def from_function(cls, py_func, py_file):
            if not Path(py_file).resolve().is_relative_to(_FOLDER):
                return None
            return super().from_function(py_func, py_file)

        def get_source_stamp(self):
            return super().get_source_stamp(), _folder_stamp()

    FolderStamped.__name__ = f"FolderStamped{locator.__name__}"
    return FolderStamped


_LOCATORS = (
    caching.UserProvidedCacheLocator,
    caching.InTreeCacheLocator,
    caching.UserWideCacheLocator,
)


class _FolderCacheImpl(caching.CompileResultCacheImpl):
    """numba's cache of compiled code, with the folder-stamped locators tried first: for the
    functions made here only (:class:`_PackageCache`), numba's own caches keep its list."""

    _locator_classes = [
        *(_folder_stamped(c) for c in _LOCATORS),  # type: ignore[list-item]  # numba's stub
        *caching.CompileResultCacheImpl._locator_classes,
    ]


_PackageCache._impl_class = _FolderCacheImpl
