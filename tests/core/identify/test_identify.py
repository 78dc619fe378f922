"""Identification validated on logs made independently (tests/core/identify/synthetic.py:
scipy's DOP853 of eqs. (3)-(4), independent pose noise σ = 0.01): what issue 28 asks of a
60 s excitation run, and what the log cannot determine left out with its reason."""

from __future__ import annotations

import numpy as np
import pytest
from diffobs.core.identify.identify import Geometry, identify
from diffobs.core.identify.log import log_of

from .synthetic import PAPER, make_log

GEOMETRY = Geometry(PAPER["wheel_radius"], PAPER["half_axle"])
COEFFICIENTS = ("fv1", "fv2", "fw1", "fw2")


def _truth(p: dict) -> dict[str, float]:
    return {"robot.mass": p["mass"], "robot.inertia": p["inertia"],
            **{f"friction.{k}": p[k] for k in (*COEFFICIENTS, "alpha1", "alpha2")}}  # fmt: skip


def _check_recovered(result, p):
    truth = _truth(p)
    for key, true in truth.items():
        v = result.value(key)
        assert v.status == "identified", (key, v.reason)
        assert abs(v.value - true) <= 3 * v.se, (key, v.value, true, v.se)  # within 3 SE
        rel = abs(v.value / true - 1)
        bar = 0.01 if key.startswith("robot.") else 0.10 if "alpha" in key else 0.05
        assert rel <= bar, (key, rel)
        if "alpha" in key:  # the profile interval holds the truth at 95 %: here, its ends
            assert v.interval[0] < v.value < v.interval[1]
    assert abs(result.chi2_reduced - 1) < 0.03  # the noise is white: χ²ᵣ ≈ 1 ± a few 1/√N


@pytest.fixture(scope="module")
def paper():
    inputs, p, _ = make_log()
    return identify(log_of(inputs), GEOMETRY), p


@pytest.mark.slow
def test_the_papers_parameters_are_recovered(paper):
    result, p = paper
    _check_recovered(result, p)
    assert result.spread.rank == 13 and not result.combinations


def test_the_diagnostics_describe_the_excitation(paper):
    result, _ = paper
    v, omega = result.diagnostics
    assert v.reversals >= 10 and omega.reversals >= 10  # a 20 s period, lines to 1 Hz, 60 s
    assert min(v.beyond + omega.beyond) > 0.2  # well beyond 3/α both ways
    assert v.zone == pytest.approx(3 / result.value("friction.alpha1").value)


@pytest.mark.slow
def test_friction_half_and_one_and_a_half_of_the_papers():
    changes = {"fv1": 0.225, "fv2": 0.07, "alpha1": 180.0, "fw1": 0.065, "fw2": 0.225,
               "alpha2": 55.0}  # fmt: skip
    inputs, p, _ = make_log(**changes)
    _check_recovered(identify(log_of(inputs), GEOMETRY), p)


@pytest.mark.slow
def test_speeds_inside_the_linear_zone_leave_alpha_out():
    """rms 0.02 m/s² and 0.02 rad/s²: the speeds stay below 3/α (≈ 0.025), where
    fv2·tanh(α1·v) ≈ fv2·α1·v; σ = 1 mm so the small motion is seen at all."""
    inputs, p, _ = make_log(rms=(0.02, 0.02), sigma=0.001)
    result = identify(log_of(inputs), GEOMETRY)
    for key in ("fv1", "fv2", "alpha1", "fw1", "fw2", "alpha2"):
        v = result.value(f"friction.{key}")
        assert v.status == "not identified" and v.value is None
        assert "linear zone" in v.reason
    combos = {what: (value, se) for what, value, se in result.combinations}
    for what, true in (("fv1 + fv2·alpha1", p["fv1"] + p["fv2"] * p["alpha1"]),
                       ("fw1 + fw2·alpha2", p["fw1"] + p["fw2"] * p["alpha2"])):  # fmt: skip
        value, se = combos[what]
        assert abs(value - true) <= 3 * se and se < 0.1 * true, (what, value, true, se)
    for key in ("robot.mass", "robot.inertia"):
        v = result.value(key)
        assert abs(v.value - p[key.split(".")[1]]) <= 3 * v.se


@pytest.mark.slow
def test_no_reversals_leave_alpha_out():
    """A forward drift (u1 offset 0.2 m/s² against Coulomb's 0.14 and the viscous term),
    a multisine of 0.05 rms on top: v stays positive after the start, so α1 only scales a
    constant offset; the reversal rule leaves it out before any profile is taken."""
    inputs, p, states = make_log(rms=(0.05, 0.6), offset=(0.2, 0.0))
    assert states[2000:, 3].min() > 0.05  # the log's v never reverses after the start
    result = identify(log_of(inputs), GEOMETRY)
    alpha = result.value("friction.alpha1")
    assert alpha.status == "not identified"
    assert "revers" in alpha.reason, alpha.reason
    assert result.value("friction.alpha2").status == "identified"
    mass = result.value("robot.mass")
    assert abs(mass.value / p["mass"] - 1) < 0.01


def test_a_held_parameter_is_held():
    inputs, p, _ = make_log(duration=30.0)
    result = identify(log_of(inputs), GEOMETRY, {"friction.alpha1": 120.0})
    held = result.value("friction.alpha1")
    assert held.status == "fixed" and held.value == 120.0
    assert result.result.p[3] == np.log(120.0)
    assert result.value("friction.fv2").status == "identified"


@pytest.mark.slow
def test_a_channel_never_excited_is_not_identified():
    """No torque difference: ω ≡ 0, and nothing of the rotation channel is seen."""
    inputs, p, _ = make_log(duration=30.0, rms=(0.3, 0.0))
    result = identify(log_of(inputs), GEOMETRY)
    inertia = result.value("robot.inertia")
    assert inertia.status == "not identified" and "rank" in inertia.reason
    for key in ("fw1", "fw2", "alpha2"):
        assert result.value(f"friction.{key}").status == "not identified", key
    assert result.value("robot.mass").status == "identified"
    assert not any("fw1 + fw2" in what for what, _, _ in result.combinations)


def test_after_its_warm_up_identify_loads_nothing_more():
    """What identify compiles is all loaded by ``warm_up_identify``, so the CLI's compile
    notice (said before it) covers every compile."""
    import gc

    from diffobs.core import warm_up_identify
    from numba.core.dispatcher import Dispatcher

    def loaded():
        return {(d.py_func.__qualname__, len(d.overloads)) for d in gc.get_objects()
                if issubclass(type(d), Dispatcher)}  # fmt: skip

    warm_up_identify()
    before = loaded()
    inputs, _, _ = make_log(duration=5.0)
    identify(log_of(inputs), GEOMETRY)
    assert loaded() - before == set()
