"""A toy observer defined and registered in the tests alone (tests/toy_observer.py) runs
through run, estimate, report, info and layout with no line changed anywhere else; nothing
outside core/sim/observers/ names an observer's kind."""

from __future__ import annotations

import ast
import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import toy_observer
from click.testing import CliRunner
from diffobs.cli.main import main
from diffobs.core import COL, load_spec, simulate_arrays
from diffobs.core.sim.observers import OBSERVERS, register, unregister
from mcap.reader import make_reader
from reference import initial_state, reference_rhs
from scipy.integrate import solve_ivp

REPO = Path(__file__).resolve().parents[4]
TOY = ["observer={kind: toy-tracker, bandwidth_hz: 5}", "checks=[]"]


@pytest.fixture(scope="module")
def toy() -> Iterator[str]:
    """The toy, registered for this module's tests and removed after them, so that the
    rest of the suite (the spec's generated reference among it) sees the shipped registry."""
    register(toy_observer.OBSERVER)
    yield toy_observer.KIND
    unregister(toy_observer.KIND)
    assert toy_observer.KIND not in OBSERVERS


def _invoke(*args: str):
    result = CliRunner().invoke(main, [str(a) for a in args])
    return result


def _fields(path: Path) -> dict[str, list[str]]:
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    out = {}
    for channel in summary.channels.values():
        schema = summary.schemas[channel.schema_id]
        if channel.message_encoding == "json" and schema.name.startswith("diffobs."):
            out[channel.topic] = sorted(json.loads(schema.data)["properties"])
    return out


def test_the_toy_agrees_with_its_definition_solved_by_dop853(toy, paper_open_loop_path):
    """Noise-free open loop (its controller does not read the observer): the kernel's v̂, ω̂,
    θ̂ against the plant of tests/reference.py and the toy's equations (the module's
    docstring) written here again with numpy, integrated together by DOP853 at rtol 1e-11."""
    spec = load_spec(paper_open_loop_path, [*TOY, "noise={kind: none}", "duration=2"]).spec
    rows = simulate_arrays(spec)
    data = spec.model_dump(mode="python")
    i = data["initial"]
    w_n = 2.0 * np.pi * 5.0
    data["observer"] = {"a1": 7, "a3": 9, "lambda5": 4, "coulomb": True,
                        "dynamic_scaling": True, "friction": "plant"}  # fmt: skip

    def rhs(t, s):  # the plant (and the I&I's states, unused), then ξ, η of x, y, θ
        e = s[0:3] - s[9:12]
        return np.concatenate([reference_rhs(t, s[:9], data), s[12:15] + 2 * w_n * e, w_n**2 * e])

    pose = [i["x"], i["y"], i["theta"]]
    s0 = np.array([*initial_state(data), *pose, 0.0, 0.0, 0.0])
    t = rows[:, COL["t"]]
    sol = solve_ivp(rhs, (0.0, t[-1]), s0, method="DOP853", rtol=1e-11, atol=1e-12,
                    t_eval=t, max_step=1e-2)  # fmt: skip
    eta_x, eta_y, eta_th = sol.y[12], sol.y[13], sol.y[14]
    theta = sol.y[2]
    v_hat = np.cos(theta) * eta_x + np.sin(theta) * eta_y
    assert np.abs(rows[:, COL["v_hat"]] - v_hat).max() < 1e-8
    assert np.abs(rows[:, COL["omega_hat"]] - eta_th).max() < 1e-8
    assert np.abs(rows[:, COL["theta_hat"]] - sol.y[11]).max() < 1e-8
    assert rows[0, COL["v_hat"]] == 0.0  # η starts at 0


@pytest.mark.slow
def test_every_command_takes_the_toy(toy, tmp_path, paper_open_loop_path):
    run = tmp_path / "toy.mcap"
    result = _invoke("run", paper_open_loop_path, *sum((["--set", s] for s in TOY), []),
                     "--set", "duration=2", "-o", run)  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "not used by the toy-tracker observer" in result.stderr
    fields = _fields(run)
    assert fields["/observer/estimate"] == ["omega_hat", "t", "theta_hat", "v_hat"]
    assert fields["/observer/error"] == ["omega_bar", "t", "v_bar"]

    estimate = tmp_path / "toy-estimate.mcap"
    result = _invoke("estimate", run, "--spec", paper_open_loop_path,
                     *sum((["--set", s] for s in TOY), []), "-o", estimate)  # fmt: skip
    assert result.exit_code == 0, result.output
    assert _fields(estimate)["/observer/estimate"] == ["omega_hat", "t", "theta_hat", "v_hat"]

    for path in (run, estimate):
        result = _invoke("report", path, "-o", path.with_suffix(".html"))
        assert result.exit_code == 0, result.output
        assert "toy-tracker" in path.with_suffix(".html").read_text(encoding="utf-8")
        result = _invoke("info", path)
        assert result.exit_code == 0 and "toy-tracker" in result.output, result.output
    result = _invoke("layout", run, "-o", tmp_path / "layout.json")
    assert result.exit_code == 0, result.output
    assert json.loads((tmp_path / "layout.json").read_text(encoding="utf-8"))


def test_the_package_cache_keeps_no_foreign_observer(toy, tmp_path, paper_open_loop_path):
    """The toy's kernel is compiled in memory only: no index of the package's numba cache
    names its module, which another process could not import (core/sim/numba_jit.py)."""
    from diffobs.core.sim import kernel, offline

    rows = simulate_arrays(load_spec(paper_open_loop_path, [*TOY, "duration=0.1"]).spec)
    assert len(rows) == 101
    functions = (kernel.run_ticks, offline.observe_ticks)
    folders = {Path(function.stats.cache_path) for function in functions}
    indexes = [p for folder in folders for p in folder.parent.rglob("*.nbi")]
    assert indexes, folders
    assert not [p for p in indexes if b"toy_observer" in p.read_bytes()]


def test_a_second_observer_of_a_kind_is_refused(toy):
    other = toy_observer.OBSERVER.__class__(**{**vars(toy_observer.OBSERVER)})
    with pytest.raises(ValueError, match="registered already"):
        register(other)


KINDS = {kind for kind in OBSERVERS} | {"toy-tracker"}


def _literals(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            if node.value in KINDS:
                found.append((node.lineno, node.value))
        if isinstance(node, ast.Attribute) and node.attr == "fd":
            found.append((node.lineno, ".fd"))
    return found


def test_nothing_outside_the_observers_names_a_kind():
    """No string literal equal to an observer's kind, and no ``.fd``, in core/, cli/ and
    reports/ outside core/sim/observers/ (the default observer is the registry's)."""
    wrong = []
    for folder in ("core", "cli", "reports"):
        for path in (REPO / folder).rglob("*.py"):
            if (REPO / "core" / "sim" / "observers") in path.parents:
                continue
            wrong += [f"{path.relative_to(REPO)}:{line}: {what}" for line, what in _literals(path)]
    assert not wrong, "\n".join(wrong)
