"""The standard errors are honest: a parametric bootstrap (the identified model simulated,
fresh noise of the estimated σ, refitted, B times) spreads its estimates as the
χ²ᵣ-scaled Jacobian says."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from diffobs.core.identify.identify import Geometry, identify
from diffobs.core.identify.log import log_of
from diffobs.core.identify.output_error import fit
from diffobs.core.identify.trajectory import NAMES, simulate

from .synthetic import PAPER, make_log

B = 30


@pytest.mark.slow
def test_standard_errors_match_a_parametric_bootstrap():
    inputs, _, _ = make_log(duration=20.0)
    log = log_of(inputs)
    result = identify(log, Geometry(PAPER["wheel_radius"], PAPER["half_axle"]))
    assert result.spread.rank == 13
    p = result.result.p
    predicted = log.at_samples(simulate(p, log.u, log.h, False)[0][:, :3])
    rng = np.random.default_rng(11)
    sigma = log.sigma * np.sqrt(result.chi2_reduced)  # the noise the fit's residuals show
    estimates = []
    for _ in range(B):
        pose = predicted + rng.standard_normal(predicted.shape) * sigma
        estimates.append(fit(dataclasses.replace(log, pose=pose), p).p)
    spread = np.std(estimates, axis=0, ddof=1)
    for i, name in enumerate(NAMES[:8]):
        ratio = spread[i] / result.spread.se(name)
        # an SD from B = 30 draws is within ±13 % (one σ) of the true one: [0.6, 1.6] is > 3σ
        assert 0.6 < ratio < 1.6, (name, ratio)
