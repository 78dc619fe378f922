"""Measurement noise: seeded, held between draws, shared or per target, block-independent."""

from __future__ import annotations

import numpy as np
from diffobs.core import COL, load_spec, simulate_arrays
from diffobs.core.sim.noise import NoiseSource, noise_generator
from diffobs.core.spec.model import GaussianNoise, UniformNoise


def _gaussian(**changes):
    base = {"kind": "gaussian", "std": 0.01, "rate_hz": 100.0, "targets": ("x", "y", "theta")}
    return GaussianNoise.model_validate({**base, **changes})


def test_blocks_equal_one_draw():
    """The rows served in windows are exactly those of one up-front draw from the seed."""
    source = NoiseSource(_gaussian(shared=False), seed=7)
    pieces = [source.window(0, 9), source.window(9, 30)[1:], source.window(30, 31)[1:]]
    blocks = np.concatenate(pieces)
    expected = 0.01 * noise_generator(7).standard_normal((32, 3))
    np.testing.assert_array_equal(blocks, expected)


def test_released_rows_go_and_the_windows_stay_one_draw():
    """A window after ``release`` starts where the last one ended (as a run's blocks do):
    the source then holds one row, not a block's, and the rows are still one draw's."""
    source = NoiseSource(_gaussian(shared=False), seed=7)
    pieces = [source.window(0, 9)]
    source.release(9)
    assert source._rows.shape == (1, 3) and source._rows.base is None  # a copy, not a view
    pieces.append(source.window(9, 30)[1:])
    source.release(40)  # past what was drawn: the held rows end where the generator is
    assert len(source._rows) == 0
    pieces.append(source.window(31, 31))
    expected = 0.01 * noise_generator(7).standard_normal((32, 3))
    np.testing.assert_array_equal(np.concatenate(pieces), expected)


def test_shared_noise_is_one_signal_and_targets_mask():
    rows = NoiseSource(_gaussian(targets=("x", "theta")), seed=3).window(0, 999)
    assert np.array_equal(rows[:, 0], rows[:, 2])
    assert not rows[:, 1].any()
    assert abs(rows[:, 0].std() - 0.01) < 0.001  # 1000 draws: std within ~2.2σ of 0.01


def test_uniform_noise_bounds():
    noise = UniformNoise.model_validate(
        {"kind": "uniform", "half_width": 0.02, "rate_hz": 100.0, "shared": False}
    )
    rows = NoiseSource(noise, seed=3).window(0, 4999)
    assert np.abs(rows).max() <= 0.02
    assert abs(rows.std() - 0.02 / np.sqrt(3)) < 0.0005


def test_noise_is_held_between_draws_and_added_to_measurements(paper_open_loop_path):
    spec = load_spec(paper_open_loop_path, ["duration=0.1", "noise.rate_hz=100"]).spec
    rows = simulate_arrays(spec)  # 1 kHz log, 100 Hz noise: 10 ticks per draw
    n = rows[:, COL["noise_x"]]
    assert len(np.unique(n[:10])) == 1 and n[10] != n[9]
    assert len(np.unique(n)) == 11  # draws 0..10 over ticks 0..100
    np.testing.assert_array_equal(rows[:, COL["x_m"]], rows[:, COL["x"]] + n)
    np.testing.assert_array_equal(rows[:, COL["theta_m"]], rows[:, COL["theta"]] + n)


def test_variants_see_the_same_noise(paper_open_loop_path):
    """The realisation depends on the seed only, not on the observer or controller."""
    a = simulate_arrays(load_spec(paper_open_loop_path, ["duration=1"]).spec)
    b = simulate_arrays(load_spec(paper_open_loop_path, ["duration=1", "observer.a1=3"]).spec)
    c = simulate_arrays(load_spec(paper_open_loop_path, ["duration=1", "seed=2"]).spec)
    assert np.array_equal(a[:, COL["noise_x"]], b[:, COL["noise_x"]])
    assert not np.array_equal(a[:, COL["noise_x"]], c[:, COL["noise_x"]])


def test_zero_std_is_the_noise_free_system(paper_open_loop_path):
    a = simulate_arrays(load_spec(paper_open_loop_path, ["duration=1", "noise.std=0"]).spec)
    b = simulate_arrays(load_spec(paper_open_loop_path, ["duration=1", "noise={kind: none}"]).spec)
    np.testing.assert_array_equal(a, b)


def test_windowed_draws_equal_one_draw_of_numpy():
    """Every kind and width, drawn in windows, equals numpy's Generator drawing the same
    shape at once, bit for bit."""
    uniform = {"kind": "uniform", "half_width": 0.02, "rate_hz": 100.0}
    for noise, shared in [(_gaussian(shared=True), True), (_gaussian(shared=False), False)] + [
        (UniformNoise.model_validate({**uniform, "shared": s}), s) for s in (True, False)
    ]:
        source = NoiseSource(noise, seed=11)
        rows = np.concatenate([source.window(0, 99), source.window(100, 1000)])
        rng, width = noise_generator(11), 1 if shared else 3
        if noise.kind == "gaussian":
            expected = rng.standard_normal((1001, width)) * noise.std
        else:
            expected = rng.uniform(-noise.half_width, noise.half_width, (1001, width))
        np.testing.assert_array_equal(rows, np.broadcast_to(expected, (1001, 3)))
