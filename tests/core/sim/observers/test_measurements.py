"""The filters' measurement models beyond the pose, one correction at a time against numpy
(docs/design.md §Measurements of a filter: H = [0 A], S = HPHᵀ + R, K = PHᵀS⁻¹, Joseph
form), and what a spec may ask of them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from diffobs.core import SpecError, load_spec
from diffobs.core.sim.observers import observer_of
from diffobs.core.sim.observers.kalman_algebra import TAIL, TAIL_AT, ZERO_TAIL, pack, unpack
from diffobs.core.sim.observers.measurements import EVENT_CODE, measure

SPEC = Path(__file__).resolve().parents[4] / "experiments" / "paper_open_loop.yaml"
STD = {"wheel_speeds": 0.05, "gyro": 0.004, "twist": (0.02, 0.03)}
FILTER = (
    "observer={kind: %s, measurements: {pose: true, wheel_speeds: {std: 0.05}, gyro: "
    "{std: 0.004}, twist: {v_std: 0.02, omega_std: 0.03}}}"
)


def _numpy(x, P, kind, z, r, b):
    if kind == "wheel_speeds":
        H = np.array([[0, 0, 0, 1 / r, b / r], [0, 0, 0, 1 / r, -b / r]])
        R = STD[kind] ** 2 * np.eye(2)
    elif kind == "gyro":
        H, R, z = np.array([[0, 0, 0, 0, 1.0]]), np.array([[STD[kind] ** 2]]), z[:1]
    else:
        H = np.hstack([np.zeros((2, 3)), np.eye(2)])
        R = np.diag(np.square(STD[kind]))
    S = H @ P @ H.T + R
    K = np.linalg.solve(S, H @ P).T
    A = np.eye(5) - K @ H
    return x + K @ (z - H @ x), A @ P @ A.T + K @ R @ K.T, z - H @ x, S


@pytest.mark.parametrize("filter_kind", ["ekf", "kinematic-ekf"])
@pytest.mark.parametrize("kind", ["wheel_speeds", "gyro", "twist"])
def test_one_correction_against_numpy(filter_kind, kind):
    spec = load_spec(SPEC, [FILTER % filter_kind, "checks=[]"], recording=True).spec
    p = observer_of(spec).params(spec)
    rng = np.random.default_rng(7)
    for _ in range(20):
        a = rng.standard_normal((5, 5))
        P = a @ a.T + 0.1 * np.eye(5)
        x = rng.standard_normal(5)
        z = rng.standard_normal(2)
        o = pack(x, P, (2.5, 0.0, 7.0, 0.0, 0.0, 0.0, 0.0, 0.0))
        got, ok = measure(p, o, EVENT_CODE[kind], (z[0], z[1]))
        assert ok
        x_got, P_got = unpack(got)
        x_ref, P_ref, y, S = _numpy(x, P, kind, z, spec.robot.wheel_radius, spec.robot.half_axle)
        np.testing.assert_allclose(x_got, x_ref, rtol=0, atol=1e-12)
        np.testing.assert_allclose(P_got, 0.5 * (P_ref + P_ref.T), rtol=0, atol=1e-12)
        tail = dict(zip(TAIL, got[TAIL_AT:], strict=True))
        assert tail["nis"] == 2.5  # the held NIS is the pose's
        assert tail["innovation_kind"] == EVENT_CODE[kind]
        assert tail["corrections"] == 8.0
        # e = L⁻¹·ỹ with numpy's Cholesky factor, its NIS ỹᵀS⁻¹ỹ and ln det S
        e = np.linalg.solve(np.linalg.cholesky(S), y)
        e_got = [tail[f"innovation_{i}"] for i in range(3)]
        np.testing.assert_allclose(e_got, np.pad(e, (0, 3 - len(e))), rtol=0, atol=1e-10)
        assert tail["innovation_nis"] == pytest.approx(y @ np.linalg.solve(S, y), rel=1e-12)
        assert tail["innovation_log_det"] == pytest.approx(np.linalg.slogdet(S)[1], rel=1e-12)


def test_a_kind_the_filter_does_not_use_leaves_it_as_it_was():
    spec = load_spec(SPEC, ["observer={kind: kinematic-ekf}", "checks=[]"]).spec
    p = observer_of(spec).params(spec)
    o = pack(np.arange(5.0), np.eye(5), ZERO_TAIL)
    for code in EVENT_CODE.values():
        assert measure(p, o, code, (1.0, 2.0)) == (o, True)


@pytest.mark.parametrize(
    ("sets", "key", "words"),
    [
        (["observer={kind: kinematic-ekf, measurements: {gyro: {std: 0.01}}}"],
         "observer.measurements",
         "a simulated run measures the pose and what spec.sensors adds, not gyro"),
        (["observer={kind: wheel-odometry}"], "observer.kind",
         "wheel-odometry reads the wheel speeds: give the run sensors.wheel_encoders"),
        (["observer={kind: ekf, measurements: {pose: false, gyro: {std: 0.01}}}"],
         "observer.measurements", "the gyro alone gives ω only"),
    ],
)  # fmt: skip
def test_what_a_spec_may_ask(sets, key, words):
    with pytest.raises(SpecError) as caught:
        load_spec(SPEC, [*sets, "checks=[]"])
    assert caught.value.key == key and words in str(caught.value)
    if key != "observer.measurements" or "alone" not in words:
        assert load_spec(SPEC, [*sets, "checks=[]"], recording=True).spec  # a recording's: fine


@pytest.mark.parametrize("shared", [False, True])
def test_the_pose_correction_keeps_its_innovation(shared):
    """The pose's tail (docs/design.md §Innovation tests) against numpy: e = L⁻¹·ỹ, the NIS
    and ln det S with S = P_pose + R, R = σσᵀ when one noise is shared."""
    from diffobs.core.sim.observers.continuous_discrete import correct, measurement_covariance

    sigma = (0.01, 0.02, 0.015)
    r = measurement_covariance(sigma, shared)
    R = np.outer(sigma, sigma) if shared else np.diag(np.square(sigma))
    rng = np.random.default_rng(3)
    a = rng.standard_normal((5, 5))
    P = 1e-4 * (a @ a.T + 0.1 * np.eye(5))
    x = rng.standard_normal(5)
    m = (x[0] + 0.01, x[1] - 0.02, x[2] + 0.03, 0.0, 0.0)
    got, ok = correct(pack(x, P, ZERO_TAIL), m, r)
    assert ok
    tail = dict(zip(TAIL, got[TAIL_AT:], strict=True))
    y, S = np.array([0.01, -0.02, 0.03]), P[:3, :3] + R
    e = np.linalg.solve(np.linalg.cholesky(S), y)
    np.testing.assert_allclose([tail[f"innovation_{i}"] for i in range(3)], e, rtol=1e-9)
    assert tail["nis"] == tail["innovation_nis"] == pytest.approx(y @ np.linalg.solve(S, y))
    assert tail["innovation_log_det"] == pytest.approx(np.linalg.slogdet(S)[1], rel=1e-12)
    assert (tail["innovation_kind"], tail["corrections"]) == (0.0, 1.0)
