"""The innovation tests (docs/design.md §Innovation tests): the streamed autocorrelation is
numpy's on the whole sequence, the χ² band is scipy's, white noise is white and an AR(1)
is not, and a real filter whose q is far too small for its model error is flagged."""

from __future__ import annotations

import numpy as np
import pytest
from diffobs.core.runs.innovations import LAGS, Autocorrelation, InnovationTally
from diffobs.core.signals import COL, N_COLUMNS
from scipy.stats import chi2


def _numpy_rho(e: np.ndarray, lags: int) -> np.ndarray:
    d = e - e.mean()
    return np.array([np.dot(d[:-lag], d[lag:]) for lag in range(1, lags + 1)]) / np.dot(d, d)


def test_the_streamed_autocorrelation_is_the_whole_sequences():
    rng = np.random.default_rng(5)
    e = 0.3 + rng.standard_normal(5000)
    acf = Autocorrelation()
    cuts = np.sort(rng.choice(np.arange(1, len(e)), 40, replace=False))
    for piece in np.split(e, cuts):  # pieces shorter and longer than the lags
        acf.add(piece)
    np.testing.assert_allclose(acf.result(), _numpy_rho(e, LAGS), rtol=0, atol=1e-12)


def _rows(e: np.ndarray, nis: np.ndarray, code: int = 0, per_row: int = 1) -> np.ndarray:
    """Rows of a filter's log whose tail holds correction i at row i·per_row."""
    n = len(e) * per_row
    rows = np.zeros((n, N_COLUMNS))
    rows[:, COL["t"]] = np.arange(n) * 1e-3
    for i in range(len(e)):
        r = rows[i * per_row : (i + 1) * per_row]
        r[:, COL["corrections"]] = i + 1
        r[:, COL["innovation_kind"]] = code
        r[:, [COL[f"innovation_{j}"] for j in range(e.shape[1])]] = e[i]
        r[:, COL["innovation_nis"]] = nis[i]
        r[:, COL["innovation_log_det"]] = -9.0
    return rows


@pytest.mark.parametrize("per_row", [1, 3])  # a correction held over several rows counts once
def test_white_innovations_are_white_and_their_nis_is_inside_the_band(per_row):
    rng = np.random.default_rng(9)
    e = rng.standard_normal((4000, 3))
    nis = (e**2).sum(axis=1)
    tally = InnovationTally()
    rows = _rows(e, nis, per_row=per_row)
    for block in np.array_split(rows, 7):
        tally.add(block)
    got = tally.result()
    n = len(e)
    assert got["seen"] == got["corrections"] == n
    pose = got["nis_mean"]["pose"]
    assert pose["value"] == pytest.approx(nis.mean(), rel=1e-12)
    np.testing.assert_allclose(pose["band"], chi2.ppf([0.025, 0.975], 3 * n) / n, rtol=1e-12)
    assert pose["within"] is bool(pose["band"][0] <= nis.mean() <= pose["band"][1])
    w = got["innovation_whiteness"]["pose"]
    np.testing.assert_allclose(w["autocorrelation"]["y"], _numpy_rho(e[:, 1], LAGS), atol=1e-12)
    outside = sum((np.abs(_numpy_rho(e[:, j], LAGS)) > 1.96 / np.sqrt(n)).sum() for j in range(3))
    assert w["share_outside"] == outside / (3 * LAGS)
    assert w["white"] is bool(outside / (3 * LAGS) <= 0.1)
    assert w["white"]
    expected = -0.5 * (nis + -9.0 + 3 * np.log(2 * np.pi)).sum()
    assert got["log_likelihood"] == pytest.approx(expected, rel=1e-12)


def test_correlated_innovations_are_not_white():
    rng = np.random.default_rng(2)
    w = rng.standard_normal(4000)
    e = np.empty(4000)
    e[0] = w[0]
    for i in range(1, len(e)):  # AR(1), φ = 0.5: ρ(ℓ) = 0.5^ℓ
        e[i] = 0.5 * e[i - 1] + w[i]
    tally = InnovationTally()
    tally.add(_rows(e[:, None], e**2, code=2))  # the gyro: one component
    result = tally.result()["innovation_whiteness"]["gyro"]
    assert not result["white"]
    assert result["autocorrelation"]["omega"][0] == pytest.approx(0.5, abs=0.05)


@pytest.mark.slow
def test_a_filter_with_q_far_too_small_for_its_model_error_is_not_white():
    """The EKF believing in no friction on the paper's open loop (σ = 0.01 on x, y, θ
    independently): at q = 1e-7 the friction it leaves out makes its innovations
    correlated (measured: every lag outside); at its shipped q = 0.01 they are white
    (measured 8.7 % of the lags outside)."""
    import diffobs

    belief = "{fv1: 0, fv2: 0, alpha1: 1, fw1: 0, fw2: 0, alpha2: 1}"
    base = ("paper_open_loop.yaml", f"observer={{kind: ekf, friction: {belief}}}",
            "noise.shared=false", "checks=[]")  # fmt: skip
    small = diffobs.simulate(*base, "observer.process_noise={v: 1.0e-7, omega: 1.0e-7}")
    shipped = diffobs.simulate(*base)
    assert not small.diagnostics["innovation_whiteness"]["pose"]["white"]
    assert small.diagnostics["innovation_whiteness"]["pose"]["share_outside"] > 0.9
    assert shipped.diagnostics["innovation_whiteness"]["pose"]["white"]
    assert shipped.diagnostics["nis_mean"]["pose"]["corrections"] == 20000
