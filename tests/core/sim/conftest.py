"""Fixtures of the simulation's tests: its two builds, and exact arithmetic to check them by."""

from __future__ import annotations

from decimal import localcontext

import pytest
from plain_build import compiled, plain


@pytest.fixture(params=[compiled, plain], ids=["compiled", "plain"])
def fastmath_build(request):
    """core/sim/fastmath.py compiled (numba) and as plain Python, in turn."""
    return request.param("fastmath")


@pytest.fixture
def decimal_60():
    """``decimal`` at 60 digits for the test, the process's own context left as it was."""
    with localcontext() as context:
        context.prec = 60
        yield
