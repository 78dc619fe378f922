"""core/sim/kernel.py: the numba build and the plain-Python build (tests/plain_build.py) of one
source keep each other honest."""

from __future__ import annotations

import types

import numpy as np
import pytest
from diffobs.core import COLUMNS, load_spec, simulate_arrays
from plain_build import compiled, plain


def test_plain_build_is_really_plain_python():
    """Each compiled function of the simulation's modules is a numba dispatcher in the package
    and a plain Python function in the plain build, from the same file."""
    modules = ("kernel", "plant", "controller", "offline")  # rk4, observers.calls: overloads
    observers = [f"observers.{kind}" for kind in ("immersion_invariance", "finite_difference")]
    for module in (*modules, *observers):
        fast, slow = compiled(module), plain(module)
        assert slow.__file__ == fast.__file__
        names = [name for name, value in vars(fast).items() if hasattr(value, "py_func")]
        assert names, module
        for name in names:
            assert isinstance(getattr(slow, name), types.FunctionType), (module, name)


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
        ("identify_excitation.yaml", []),  # the open-loop multisine
    ],
)
def test_compiled_and_plain_agree(experiments, scenario, overrides):
    spec = load_spec(experiments / scenario, ["duration=0.5", *overrides]).spec
    fast = simulate_arrays(spec)
    slow = simulate_arrays(spec, kernel=plain("kernel"))
    assert fast.shape == slow.shape == (501, len(COLUMNS))
    difference = np.abs(fast - slow).max(axis=0)
    worst = int(difference.argmax())
    assert difference.max() <= 1e-12, (COLUMNS[worst], difference.max())
