"""Fixtures of the kernel's tests: its two builds, and exact arithmetic to check them by."""

from __future__ import annotations

from decimal import localcontext

import pytest
from diffobs.core.kernels import compiled_kernel, plain_kernel


@pytest.fixture(params=[compiled_kernel, plain_kernel], ids=["compiled", "plain"])
def kernel_build(request):
    """The compiled (numba) and the plain-Python build of core/kernel.py, in turn."""
    return request.param()


@pytest.fixture
def decimal_60():
    """``decimal`` at 60 digits for the test, the process's own context left as it was."""
    with localcontext() as context:
        context.prec = 60
        yield
