"""The numba plumbing: the decorators the simulation's compiled functions are made with.

This module imports numba and nothing of diffobs, so the physics modules read like the paper
and only ask it for a decorator. Every compiled function is cached on disk (numba's
``cache=True``: compiled once after an install, then loaded by every process) and releases
the GIL (``nogil``), so a Monte Carlo's threads run in parallel.

``error_model="numpy"`` drops numba's zero-divisor checks, which no division of the kernel
needs: steps_per_draw ≥ 1, the robot's R > 0 (spec), e^{2|x|} + 1 > 1, and r_v ≥ 1 in
z_v = v̄/r_v (eq. 22 from r_v(0) > 1, or held at 1). ``boundscheck`` is off, numba's default.
"""

from __future__ import annotations

from numba import njit

_OPTIONS = {"cache": True, "nogil": True, "boundscheck": False, "error_model": "numpy"}

jit = njit(**_OPTIONS)
"""Compile a function with diffobs's options (see the module's docstring)."""

jit_inline = njit(**_OPTIONS, inline="always")
"""As :data:`jit`, and inlined by numba into its callers: for the stages of a step, which
pass the whole parameter tuple (LLVM alone does not inline them)."""
