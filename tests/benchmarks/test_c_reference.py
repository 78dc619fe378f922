"""The C reference (benchmarks/c_reference) computes what the project's kernel computes.

Every column of the C rows is compared with ``simulate_arrays`` over the shipped paper specs,
whole, noise-free and with the paper's noise, plus a finite-difference, a state-feedback and
an all-switches-off case, the same noise rows given to both.

The tolerance. The two codes evaluate the same expressions in the same order; they differ
only where the kernel takes a shortcut that changes rounding (θ_m's cos, sin by the angle
sum from θ's and the noise's) and where the C compiler contracts a·b + c into one fused
multiply-add. Each is a few ulp, so one evaluation of the right-hand side differs by a relative
δ ≈ 8·2⁻⁵³ ≈ 1e-15 of its terms. The loops are exponentially stable (the observer
converges exponentially, the plant is under stabilising feedback), so such differences do
not grow along the run; independently rounded over N steps they add up as a random walk,
√N·δ: for the longest run here, paper_closed_loop's N = 300 000 steps, 5.5e-13 of a state's
size. A logged column multiplies a state's difference by at most its gain over the column's
size, here ≤ 100 (a3·|z_m| ≈ 45 in v̂ = v_I + a3·z_mᵀφ(θ̂), ω_c ≈ 126 over the finite-
difference's v̂, ω̂), which gives 5.5e-11. The bound below, TOLERANCE = 1e-10 of each
column's size max(1, max |column|), sits above that; any real difference in what is computed
(a stage's time, a noise row, a sign, a switch) moves some column by at least
dt·O(1) = 1e-4 or the noise's 1e-2, six orders above, and :func:`test_tolerance_has_teeth`
shows a parameter off by one part in 10⁷ fails it.

Skipped, loudly, only when the machine has no C compiler.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from diffobs.core import COLUMNS, Spec, load_spec, simulate_arrays, timing

ROOT = Path(__file__).resolve().parents[2]
EXPERIMENTS = ROOT / "experiments"

if shutil.which("cc") is None:
    pytest.skip(
        "NO C COMPILER ('cc' is not on PATH): the C reference of benchmarks/c_reference cannot "
        "be built, so its agreement with the kernel is NOT tested here",
        allow_module_level=True,
    )

sys.path.insert(0, str(ROOT))  # the repository's benchmarks/ folder
from diffobs.core.sim.noise import NoiseSource  # noqa: E402
from diffobs.core.sim.observers import observer_of  # noqa: E402

from benchmarks.c_reference import N_COLUMNS as C_COLUMNS  # noqa: E402
from benchmarks.c_reference import (  # noqa: E402
    batch_of,
    draws_needed,
    initial_of,
    params_of,
    simulate,
    simulate_many,
)

TOLERANCE = 1e-10  # of each column's size; derived in the module docstring
PAPER_NOISE = "noise={kind: gaussian, std: 0.01, rate_hz: 1000, targets: [x, y, theta]}"
NO_NOISE = "noise={kind: none}"
FD = ["observer.kind=finite-difference", "observer.cutoff_hz=20"]

CASES = {
    "open-loop-noise-free": ("paper_open_loop.yaml", [NO_NOISE]),
    "open-loop-paper-noise": ("paper_open_loop.yaml", []),
    "closed-loop-noise-free": ("paper_closed_loop.yaml", []),
    "closed-loop-paper-noise": ("paper_closed_loop.yaml", [PAPER_NOISE]),
    "finite-difference-closed-loop-noise": ("paper_closed_loop.yaml", [*FD, PAPER_NOISE]),
    "state-feedback-noise": (
        "paper_closed_loop.yaml",
        ["controller.kind=state-feedback", PAPER_NOISE],
    ),
    "switches-off-own-belief": (
        "paper_closed_loop.yaml",
        [
            PAPER_NOISE,
            "observer.coulomb=false",
            "observer.dynamic_scaling=false",
            "observer.friction={fv1: 0.2, fv2: 0.1, alpha1: 100, fw1: 0.1, fw2: 0.2, alpha2: 90}",
            "controller.friction_compensation=false",
        ],
    ),
}


def _spec(name: str) -> Spec:
    file, overrides = CASES[name]
    return load_spec(EXPERIMENTS / file, overrides).spec


def _noise(spec: Spec) -> np.ndarray:
    """The project's own draws for ``spec``, every row its run reads."""
    return NoiseSource(spec.noise, spec.seed).window(0, draws_needed(timing(spec)) - 1)


def _worst(spec: Spec, c_rows: np.ndarray, kernel_rows: np.ndarray) -> dict[str, float]:
    """Per column the C logs and the spec's observer fills: max |C − kernel| over the run,
    over the column's size max(1, max |kernel|)."""
    kernel_rows = kernel_rows[:, :C_COLUMNS]
    size = np.maximum(1.0, np.max(np.abs(kernel_rows), axis=0))
    errors = np.max(np.abs(c_rows - kernel_rows), axis=0) / size
    absent = observer_of(spec).absent
    return {c: e for c, e in zip(COLUMNS, errors.tolist(), strict=False) if c not in absent}


@pytest.mark.parametrize("name", list(CASES))
def test_every_column_matches_the_kernel(name: str) -> None:
    spec = _spec(name)
    noise = _noise(spec)
    kernel_rows = simulate_arrays(spec)
    c_rows = simulate(spec, noise)
    assert c_rows.shape == (timing(spec).n_ticks, C_COLUMNS)
    assert kernel_rows.shape == (timing(spec).n_ticks, len(COLUMNS))
    # Time and the held noise are computed identically: bit for bit.
    for column in ("t", "noise_x", "noise_y", "noise_theta"):
        j = COLUMNS.index(column)
        assert np.array_equal(c_rows[:, j], kernel_rows[:, j]), column
    errors = _worst(spec, c_rows, kernel_rows)
    worst = max(errors, key=errors.__getitem__)
    assert errors[worst] <= TOLERANCE, f"{worst}: {errors[worst]:.3g} > {TOLERANCE:g}; {errors}"


def test_tolerance_has_teeth() -> None:
    """a3 off by one part in 10⁷ in the C run moves the observer's columns far past the bound."""
    spec = _spec("open-loop-paper-noise")
    noise = _noise(spec)
    kernel_rows = simulate_arrays(spec)
    observer = spec.observer.model_copy(update={"a3": spec.observer.a3 * (1.0 + 1e-7)})
    c_rows = simulate(spec.model_copy(update={"observer": observer}), noise)
    errors = _worst(spec, c_rows, kernel_rows)
    assert errors["v_hat"] > 100 * TOLERANCE, errors["v_hat"]


def test_a_diverging_run_stops_at_the_kernels_tick() -> None:
    """Destabilising position gains: both stop at the first tick whose state is beyond the
    divergence bound. (Values are not compared: this loop is unstable, so it amplifies the
    rounding differences exponentially and the docstring's bound does not hold.)"""
    spec = load_spec(
        EXPERIMENTS / "paper_open_loop.yaml",
        [NO_NOISE, "controller.kx=-100", "controller.kc=-100", "duration=5"],
    ).spec
    kernel_rows = simulate_arrays(spec)
    c_rows = simulate(spec, _noise(spec))
    assert len(kernel_rows) < timing(spec).n_ticks  # it did diverge
    assert c_rows.shape == kernel_rows[:, :C_COLUMNS].shape
    assert np.array_equal(c_rows[:, 0], kernel_rows[:, 0])


def test_initial_state_of_finite_difference_starts_at_the_first_measurement() -> None:
    spec = _spec("finite-difference-closed-loop-noise")
    first = _noise(spec)[0]
    i = spec.initial
    s = initial_of(spec, first)
    assert s.tolist() == [i.x, i.y, i.theta, i.v, i.omega, i.x + first[0], i.y + first[1],
                          i.theta + first[2], 1.0]  # fmt: skip
    assert params_of(spec).w_c == 2.0 * np.pi * 20.0


def test_many_runs_on_threads_match_single_runs() -> None:
    """Runs on two threads give each run's rows bit for bit as one run alone; without kept
    rows (the Monte Carlo reference's reusable buffer) the same states are reached."""
    specs = [
        load_spec(EXPERIMENTS / "paper_open_loop.yaml", ["duration=1", f"seed={seed}"]).spec
        for seed in range(5)
    ]
    specs.append(load_spec(EXPERIMENTS / "paper_closed_loop.yaml", ["duration=1"]).spec)
    noises = [_noise(s) for s in specs]
    alone = [simulate(s, n) for s, n in zip(specs, noises, strict=True)]
    kept = simulate_many(specs, None, noises, threads=2)
    assert kept.rows is not None
    for rows, single in zip(kept.rows, alone, strict=True):
        assert np.array_equal(rows, single)  # the C against itself
    dropped = batch_of(specs, None, noises, keep_rows=False, block_ticks=64).run(threads=2)
    assert dropped.rows is None
    assert np.array_equal(dropped.done, kept.done)
    assert np.array_equal(dropped.states, kept.states)
    # The state reached is the one of the last row (the run stops at its last step).
    last = np.array([single[-1, [1, 2, 3, 4, 5, 16, 17, 14, 15]] for single in alone])
    assert np.array_equal(kept.states, last)


def test_params_given_directly_need_a_grid() -> None:
    spec = _spec("open-loop-noise-free")
    noise = _noise(spec)
    with pytest.raises(ValueError, match="grid"):
        simulate_many([params_of(spec)], None, [noise], threads=1)
    result = simulate_many(
        [params_of(spec)], [initial_of(spec)], [noise], threads=1, grid=timing(spec)
    )
    assert result.rows is not None
    assert np.array_equal(result.rows[0], simulate(spec, noise))  # the C against itself


def test_too_few_noise_rows_are_refused() -> None:
    spec = _spec("open-loop-paper-noise")
    with pytest.raises(ValueError, match="noise rows"):
        simulate(spec, _noise(spec)[:-1])
