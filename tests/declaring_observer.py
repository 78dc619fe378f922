"""A plug-in observer that declares output fields of its own (docs/design.md
§Declared fields): the toy tracker of tests/toy_observer.py under another kind, which also logs

- ``toy_gain`` = ω_n [1/s] on ``/observer/estimate``,
- ``toy_residual`` = θ_m − ξ_θ [rad] on ``/observer/error``.

Neither is a column of the contract: the registry adds them to the row and to the two
channels of this observer's runs. Their columns are looked up when a run starts (the
parameters carry them), not when this module is imported.
"""

from __future__ import annotations

import math
from collections import namedtuple
from typing import Literal

import toy_observer
from diffobs.core.signals import COL, ROW
from diffobs.core.sim.numba_jit import jit
from diffobs.core.sim.observers.base import Observer
from diffobs.core.spec.fields import ObserverSpec
from pydantic import Field

KIND = "toy-declaring"
DECLARES = {"toy_gain": ("/observer/estimate", "1/s"), "toy_residual": ("/observer/error", "rad")}


class ToyDeclaringSpec(ObserverSpec):
    """The toy tracker, logging its gain and its heading residual (tests/declaring_observer.py)."""

    kind: Literal["toy-declaring"]
    bandwidth_hz: float = Field(gt=0, description="ω_n / 2π [Hz]")


ToyDeclaringParams = namedtuple("ToyDeclaringParams", ("w_n", "gain_column", "residual_column"))


def params(spec) -> ToyDeclaringParams:
    w_n = 2.0 * math.pi * spec.observer.bandwidth_hz
    return ToyDeclaringParams(w_n, COL["toy_gain"], COL["toy_residual"])


@jit
def log(p, o, aux, m, v_hat, w_hat, truth, row):
    row[ROW.theta_hat] = o[2]
    row[p.gain_column] = p.w_n
    row[p.residual_column] = m[2] - o[2]


OBSERVER = Observer(
    kind=KIND,
    spec=ToyDeclaringSpec,
    summary="the toy tracker, with two fields of its own (tests)",
    states=toy_observer.OBSERVER.states,
    fields=frozenset({"theta_hat"}),
    declares=DECLARES,
    params_type=ToyDeclaringParams,
    params=params,
    start=toy_observer.start,
    prepare=toy_observer.prepare,
    estimate=toy_observer.estimate,
    rates=toy_observer.rates,
    log=log,
)
