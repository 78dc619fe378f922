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
