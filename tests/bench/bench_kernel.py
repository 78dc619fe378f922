"""The RK4 kernel's speed on the paper's open loop (section IV-A), measured as ratios in one
process: against scipy's ``solve_ivp`` (LSODA at the loosest rtol that reaches the fidelity
bound) and against the kernel's own plain-Python build.

What is timed:

- **kernel**: one ``kernel.run_ticks`` call over the whole run at dt = 1e-4, recording the
  31 signals into its output buffer at 1 kHz (no MCAP writing, no per-block Python);
  ``simulate_arrays`` is timed too, to show what the Python side of ``core/simulate.py`` adds.
- **LSODA**: ``solve_ivp(method="LSODA")`` on the same nine equations (the plain build's
  ``rhs``, the fastest pure-Python form of them), producing the state at every 1 kHz tick.
  The noise is held between draws (DESIGN §2), so with the paper's noise the right-hand side
  jumps at every draw and the solver is restarted there, once per draw interval; noise-free
  it is one call. Computing the logged signals from those states is not timed.
- **references**: noise-free, ``tests/reference.py`` (DOP853, written independently of
  ``core/``) at rtol 1e-12; with noise, which ``tests/reference.py`` does not model, DOP853
  at rtol 1e-12 through the same restarts on the plain build's ``rhs``.

Every time is the best of ``repeats`` runs, after a warm-up that compiles numba's build.
"""

from __future__ import annotations

import math
import os
import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from diffobs.core import COL, load_spec, simulate_arrays
from diffobs.core.signals import N_COLUMNS
from diffobs.core.sim._jit import compiled_kernel, plain_kernel
from diffobs.core.sim.noise import NoiseSource
from diffobs.core.sim.params import N_STATE, initial_state, pack_params
from diffobs.core.sim.timing import timing

TESTS = Path(__file__).resolve().parents[1]
SPEC = TESTS.parent / "experiments" / "paper_open_loop.yaml"
sys.path.insert(0, str(TESTS))  # tests/reference.py, as tests/conftest.py does
from reference import reference_solution  # noqa: E402

# tests/core/test_fidelity.py's bound and signals: the pose, the velocities, the observer's
# errors.
BOUND = 1e-7
COMPARED = ("x", "y", "theta", "v", "omega", "v_bar", "omega_bar", "theta_bar", "r_v_bar")
# LSODA's candidates, loosest first; atol = ATOL_PER_RTOL·rtol (states are O(0.01-3)).
RTOLS = (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11)
ATOL_PER_RTOL = 1e-2
# The references: DOP853 far tighter than the bound (tests/reference.py's max_step applies).
REF_RTOL, REF_ATOL = 1e-12, 1e-14
LSODA_REPEATS = 3  # its runs take seconds: fewer repeats than the kernel's


def machine() -> dict:
    """Where the numbers came from."""
    import numba
    import scipy

    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": model,
        "cores": os.cpu_count(),
        "load_average_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "scipy": scipy.__version__,
    }


def open_loop(duration: float | None = None, noise: bool = True, dt: float | None = None):
    """The shipped paper_open_loop spec (dt 1e-4, 1 kHz log), optionally shorter, noise-free
    or at another step."""
    overrides = [] if duration is None else [f"duration={duration:g}"]
    if not noise:
        overrides.append("noise={kind: none}")
    if dt is not None:
        overrides.append(f"integrator.dt={dt:g}")
    return load_spec(SPEC, overrides).spec


def best_of(run: Callable[[], object], repeats: int) -> float:
    """The shortest wall time of ``repeats`` calls [s]."""
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - start)
    return best


def kernel_call(spec, kernel=None) -> Callable[[], np.ndarray]:
    """A call running the whole of ``spec`` through one ``run_ticks`` into one buffer.

    Everything else (parameters, noise draws, the buffer) is prepared here, outside it.
    """
    if spec.observer.kind != "immersion-invariance":
        raise ValueError("the benchmark runs the paper's observer")
    kernel = kernel or compiled_kernel()
    g = timing(spec)
    p = pack_params(spec)
    draws = NoiseSource(spec.noise, spec.seed).window(0, g.n_steps // g.steps_per_draw)
    out = np.empty((g.n_ticks, N_COLUMNS))
    s0 = initial_state(spec)

    def run() -> np.ndarray:
        s = s0.copy()
        done = kernel.run_ticks(
            s, 0, g.n_ticks, g.steps_per_tick, g.n_steps, g.dt_ns, p, draws,
            g.steps_per_draw, 0, out,
        )  # fmt: skip
        if done != g.n_ticks:
            raise RuntimeError(f"the benchmark run diverged after {done} ticks")
        return out

    return run


def time_kernel(spec, repeats: int) -> dict:
    """µs per RK4 step of one ``run_ticks`` call over the run, and of ``simulate_arrays``."""
    run = kernel_call(spec)
    rows = run().copy()  # warm-up: numba compiles (or loads its cache) here
    if not np.array_equal(rows, simulate_arrays(spec)):
        raise RuntimeError("the timed call does not compute what simulate_arrays does")
    steps = timing(spec).n_steps
    seconds = best_of(run, repeats)
    simulate_seconds = best_of(lambda: simulate_arrays(spec), repeats)
    return {
        "steps": steps,
        "seconds": seconds,
        "us_per_step": seconds / steps * 1e6,
        "simulate_arrays_seconds": simulate_seconds,
        "simulate_arrays_us_per_step": simulate_seconds / steps * 1e6,
        "rows": rows,
    }


def time_plain(spec, repeats: int) -> dict:
    """The plain-Python build against the compiled one on the same (short) run."""
    compiled = kernel_call(spec)
    plain = kernel_call(spec, plain_kernel())
    compiled()
    steps = timing(spec).n_steps
    fast = best_of(compiled, repeats)
    slow = best_of(plain, repeats)
    return {
        "duration": spec.duration,
        "steps": steps,
        "compiled_seconds": fast,
        "plain_seconds": slow,
        "plain_us_per_step": slow / steps * 1e6,
        "ratio": slow / fast,
    }


def solve(spec, method: str, rtol: float, atol: float) -> tuple[np.ndarray, float]:
    """solve_ivp on the plain build's ``rhs``, restarted at every noise draw; the state at
    every log tick, shape (n_ticks, 9), and the wall time of the solving [s]."""
    from scipy.integrate import solve_ivp

    kernel = plain_kernel()
    g = timing(spec)
    q = kernel.model(pack_params(spec))
    draws = NoiseSource(spec.noise, spec.seed).window(0, g.n_steps // g.steps_per_draw)
    tick_ns, draw_ns, end_ns = g.tick_ns, g.steps_per_draw * g.dt_ns, g.n_steps * g.dt_ns

    def rhs(t, y, n, c_n, s_n):
        return kernel.rhs(t, tuple(y.tolist()), n, c_n, s_n, q)

    states = np.empty((g.n_ticks, N_STATE))
    s = initial_state(spec)
    states[0] = s
    tick = 1  # the next tick to record
    start = time.perf_counter()
    for j in range((end_ns + draw_ns - 1) // draw_ns):
        a_ns, b_ns = j * draw_ns, min((j + 1) * draw_ns, end_ns)
        n = tuple(draws[j].tolist())
        last = min(b_ns // tick_ns, g.n_ticks - 1)  # the last tick in (a, b]
        t_eval = [i * tick_ns / 1e9 for i in range(tick, last + 1)]
        if last * tick_ns != b_ns:
            t_eval.append(b_ns / 1e9)  # the interval's end, to restart from
        sol = solve_ivp(
            rhs, (a_ns / 1e9, b_ns / 1e9), s, method=method, rtol=rtol, atol=atol,
            t_eval=t_eval, args=(n, math.cos(n[2]), math.sin(n[2])),
        )  # fmt: skip
        if not sol.success:
            raise RuntimeError(f"solve_ivp {method} failed: {sol.message}")
        states[tick : last + 1] = sol.y[:, : last + 1 - tick].T
        tick = last + 1
        s = sol.y[:, -1]
    return states, time.perf_counter() - start


def signals(spec, states: np.ndarray) -> np.ndarray:
    """The logged rows of a state history, computed by the plain build's ``outputs``."""
    kernel = plain_kernel()
    g = timing(spec)
    q = kernel.model(pack_params(spec))
    draws = NoiseSource(spec.noise, spec.seed).window(0, g.n_steps // g.steps_per_draw)
    rows = np.empty((g.n_ticks, N_COLUMNS))
    for i in range(g.n_ticks):
        k = i * g.steps_per_tick
        n = tuple(draws[k // g.steps_per_draw].tolist())
        t = k * g.dt_ns / 1e9
        state = tuple(states[i].tolist())
        kernel.outputs(t, state, n, math.cos(n[2]), math.sin(n[2]), q, rows, i)
    return rows


def reference(spec) -> dict[str, np.ndarray]:
    """The tight reference of every compared signal on the log ticks."""
    g = timing(spec)
    if spec.noise.kind == "none":
        t = np.arange(g.n_ticks) * g.tick_ns / 1e9
        return reference_solution(spec.model_dump(mode="python"), t, REF_RTOL, REF_ATOL)
    rows = signals(spec, solve(spec, "DOP853", REF_RTOL, REF_ATOL)[0])
    return {name: rows[:, COL[name]] for name in COMPARED}


def max_error(rows: np.ndarray, ref: dict[str, np.ndarray]) -> tuple[float, str]:
    """The largest deviation over ``COMPARED`` and the signal where it is."""
    errors = {name: float(np.max(np.abs(rows[:, COL[name]] - ref[name]))) for name in COMPARED}
    worst = max(errors, key=errors.get)
    return errors[worst], worst


def tune_lsoda(spec, ref: dict[str, np.ndarray], repeats: int) -> dict:
    """LSODA at the loosest rtol whose max error against ``ref`` is ≤ ``BOUND``, its best
    time of ``repeats``, and every candidate tried.

    The decades of ``RTOLS`` are tried loosest first; when one passes after its looser
    neighbour failed, the half-decade between (3·rtol) is tried too.
    """
    tried = []

    def attempt(rtol: float) -> dict:
        atol = ATOL_PER_RTOL * rtol
        states, seconds = solve(spec, "LSODA", rtol, atol)
        error, worst = max_error(signals(spec, states), ref)
        tried.append({"rtol": rtol, "atol": atol, "seconds": seconds, "max_error": error})
        return {**tried[-1], "worst_signal": worst}

    for i, rtol in enumerate(RTOLS):
        best = attempt(rtol)
        if best["max_error"] > BOUND:
            continue
        if i > 0:
            between = attempt(3.0 * rtol)
            if between["max_error"] <= BOUND:
                best = between
        for _ in range(repeats - 1):
            best["seconds"] = min(
                best["seconds"], solve(spec, "LSODA", best["rtol"], best["atol"])[1]
            )
        return {**best, "tried": tried}
    return {"rtol": None, "atol": None, "seconds": None, "max_error": None, "tried": tried}


def compare_with_lsoda(spec, repeats: int, coarse=None) -> dict:
    """The kernel and tuned LSODA on ``spec``: times, errors against the reference, ratio.

    ``coarse``: ``spec`` at a longer step (same log ticks), timed too, to set the kernel
    beside LSODA at a like accuracy rather than at dt = 1e-4's.
    """
    kernel = time_kernel(spec, repeats)
    ref = reference(spec)
    lsoda = tune_lsoda(spec, ref, min(repeats, LSODA_REPEATS))
    kernel["max_error"], kernel["worst_signal"] = max_error(kernel.pop("rows"), ref)
    result = {"duration": spec.duration, "noise": spec.noise.kind, "kernel": kernel, "lsoda": lsoda}
    result["ratio"] = _ratio(lsoda["seconds"], kernel["seconds"])
    if coarse is not None:
        timed = {"dt": coarse.integrator.dt, **time_kernel(coarse, repeats)}
        timed["max_error"], timed["worst_signal"] = max_error(timed.pop("rows"), ref)
        result["coarse"] = timed
        result["coarse_ratio"] = _ratio(lsoda["seconds"], timed["seconds"])
    return result


def _ratio(slow: float | None, fast: float) -> float | None:
    return None if slow is None else slow / fast
