"""The numba build and the plain-Python build of core/kernel.py keep each other honest."""

from __future__ import annotations

import numpy as np
import pytest
from diffobs.core import COLUMNS, load_spec, simulate_arrays
from diffobs.core.kernels import compiled_kernel, plain_kernel


def test_plain_build_is_really_plain_python():
    assert not hasattr(plain_kernel().rhs, "py_func")  # no numba dispatcher
    assert hasattr(compiled_kernel().rhs, "py_func")
    assert plain_kernel().__file__ == compiled_kernel().__file__  # one source


@pytest.mark.parametrize(
    "scenario, overrides",
    [
        ("paper_open_loop.yaml", []),  # with the paper's noise
        ("paper_open_loop.yaml", ["noise.shared=false", "observer.coulomb=false"]),
        ("paper_closed_loop.yaml", []),
        (
            "paper_closed_loop.yaml",
            ["controller.kind=state-feedback", "observer.dynamic_scaling=false"],
        ),
        # the finite-difference baseline, with the paper's noise and in the loop
        ("paper_open_loop.yaml", ["observer.kind=finite-difference", "observer.cutoff_hz=20"]),
        ("paper_closed_loop.yaml", ["observer.kind=finite-difference", "observer.cutoff_hz=20"]),
    ],
)
def test_compiled_and_plain_agree(experiments, scenario, overrides):
    spec = load_spec(experiments / scenario, ["duration=0.5", *overrides]).spec
    fast = simulate_arrays(spec)
    slow = simulate_arrays(spec, kernel=plain_kernel())
    assert fast.shape == slow.shape == (501, len(COLUMNS))
    difference = np.abs(fast - slow).max(axis=0)
    worst = int(difference.argmax())
    assert difference.max() <= 1e-12, (COLUMNS[worst], difference.max())
