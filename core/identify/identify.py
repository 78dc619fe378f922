"""``diffobs identify``: the robot's input gains and friction from its own log.

Equation error gives a start (:mod:`.equation_error`), output error refines it
(:mod:`.output_error`), and :mod:`.uncertainty` says what the log determines. The spec
gives the wheel radius and half axle only, to turn k1, k2 into a mass and an inertia; its
mass, inertia and friction are not read, so the result cannot depend on them.

A parameter the log cannot determine is held and listed with the reason, never given a
number (docs/identify.md §Diagnostics, and what is left out):

- a channel whose speed never reverses through the tanh's zone (±3/α): its α (the Coulomb
  term is then a constant offset);
- a channel whose speed stays inside that zone (under ``LINEAR_SHARE`` of the samples
  beyond it): its α, f₁ and f₂, of which only f₁ + f₂·α is determined (and given);
- an α whose profile is flat on one side (:func:`.uncertainty.profile`): the α, and, when it
  is flat towards 0 (the linear zone again), f₁ and f₂ too;
- a parameter in a direction the Jacobian does not see (its rank), or with |corr| ≥ 0.999
  to another.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from . import equation_error
from .log import Log
from .output_error import Fit, fit
from .trajectory import NAMES, simulate
from .uncertainty import CORR_OUT, CORR_WARN, Profile, Spread, profile, spread

N_MODEL = 8  # NAMES[:8] are the model's; the rest, the initial state, are the log's
LINEAR_SHARE = 0.02  # below this share of samples beyond ±3/α: inside the linear zone
MIN_REVERSALS = 2

# The channels: their speed, parameter indices (k, f₁, f₂, ln α) and spec keys.
CHANNELS = {
    "v": ((0, 1, 2, 3), ("fv1", "fv2", "alpha1"), "m/s"),
    "omega": ((4, 5, 6, 7), ("fw1", "fw2", "alpha2"), "rad/s"),
}
# What --fix accepts: the spec key and the parameter it holds.
FIXABLE = {
    "robot.mass": 0, "friction.fv1": 1, "friction.fv2": 2, "friction.alpha1": 3,
    "robot.inertia": 4, "friction.fw1": 5, "friction.fw2": 6, "friction.alpha2": 7,
    "initial.x": 8, "initial.y": 9, "initial.theta": 10, "initial.v": 11, "initial.omega": 12,
}  # fmt: skip
SHOWN = ("robot.mass", "robot.inertia", *(k for k in FIXABLE if not k.startswith("robot.")))
UNITS = {
    "robot.mass": "kg", "robot.inertia": "kg·m²", "friction.fv1": "1/s",
    "friction.fv2": "m/s²", "friction.alpha1": "s/m", "friction.fw1": "1/s",
    "friction.fw2": "rad/s²", "friction.alpha2": "s/rad", "initial.x": "m", "initial.y": "m",
    "initial.theta": "rad", "initial.v": "m/s", "initial.omega": "rad/s",
}  # fmt: skip


@dataclass(frozen=True)
class Geometry:
    wheel_radius: float
    half_axle: float

    def to_parameter(self, key: str, value: float) -> float:
        """The spec value ``value`` of ``key`` as the parameter vector holds it."""
        if key == "robot.mass":
            return 1.0 / (value * self.wheel_radius)
        if key == "robot.inertia":
            return 2.0 * self.half_axle / (value * self.wheel_radius)
        return float(np.log(value)) if key.startswith("friction.alpha") else value

    def to_spec(self, key: str, parameter: float) -> float:
        """The inverse of :meth:`to_parameter` (each map is its own inverse up to the log)."""
        if key.startswith("friction.alpha"):
            return float(np.exp(parameter))
        return self.to_parameter(key, parameter) if key.startswith("robot.") else parameter


@dataclass(frozen=True)
class Value:
    key: str  # the spec key: robot.mass, friction.fv1, initial.x, …
    status: str  # identified | fixed | not identified
    value: float | None = None
    se: float | None = None
    interval: tuple[float | None, float | None] | None = None  # α's 95 % profile interval
    reason: str = ""

    @property
    def unit(self) -> str:
        return UNITS[self.key]


@dataclass(frozen=True)
class ChannelDiagnostics:
    name: str
    unit: str
    reversals: int
    beyond: tuple[float, float]  # share of samples above +3/α, below −3/α
    quantiles: tuple[float, float, float]  # 5 %, 50 %, 95 % of the speed
    zone: float  # 3/α


@dataclass
class Identification:
    log: Log
    geometry: Geometry
    start: np.ndarray
    result: Fit
    spread: Spread
    values: list[Value]
    diagnostics: list[ChannelDiagnostics]
    profiles: list[Profile] = field(default_factory=list)
    combinations: list[tuple[str, float, float]] = field(default_factory=list)  # (what, value, SE)
    warnings: list[str] = field(default_factory=list)
    states: np.ndarray | None = None  # the fit's x, y, θ, v, ω on the grid

    def value(self, key: str) -> Value:
        return next(v for v in self.values if v.key == key)

    @property
    def chi2_reduced(self) -> float:
        return self.result.chi2_reduced


def identify(
    log: Log,
    geometry: Geometry,
    fixed: dict[str, float] | None = None,
    progress: Callable[[str], None] = lambda stage: None,
) -> Identification:
    """Identify the model on ``log``; ``fixed`` holds spec keys at values (``--fix``);
    ``progress`` is told each stage as it starts."""
    fixed = dict(fixed or {})
    progress("equation error (the start)")
    start = equation_error.start(log)
    free = np.ones(len(NAMES), bool)
    p = start.copy()
    for key, value in fixed.items():
        p[FIXABLE[key]] = geometry.to_parameter(key, value)
        free[FIXABLE[key]] = False
    progress("output error")
    result = fit(log, p, free)
    out: dict[int, str] = {}  # parameter index → why it is not identified
    linear = []  # channels inside the linear zone: f₁ carries f₁ + f₂·α, with f₂ = 0 held
    for d, (name, (idx, keys, _)) in zip(_diagnostics(log, result), CHANNELS.items(), strict=True):
        _, f1, f2, la = idx
        if sum(d.beyond) < LINEAR_SHARE and free[f1]:
            linear.append(name)
            why = (
                f"{name} stays inside the tanh's linear zone (|{name}| < 3/α on "
                f"{100 * (1 - sum(d.beyond)):.1f} % of the samples): only "
                f"{keys[0]} + {keys[1]}·{keys[2]} is determined"
            )
            out.update({i: why for i in (f1, f2, la) if free[i]})
        elif d.reversals < MIN_REVERSALS and free[la]:
            out[la] = (
                f"{name} reverses {d.reversals} time(s) through ±3/α: without reversals the "
                "Coulomb term is a constant offset"
            )
    profiles = []
    for idx, keys, _ in CHANNELS.values():
        la = idx[3]
        if not free[la] or la in out:
            continue
        first = spread(result, NAMES)
        step = first.se(NAMES[la]) if NAMES[la] in first.names else np.nan
        step = step if np.isfinite(step) and 1e-4 < step < 1.0 else np.log(1.5)
        progress(f"the profile of {keys[2]}")
        prof = profile(log, result, la, NAMES[la], step)
        if prof.lower is not None:  # the fit had stopped short of the minimum: go on from there
            result = fit(log, prof.lower.p, result.free)
            prof = profile(log, result, la, NAMES[la], step)
        profiles.append(prof)
        if prof.low is None or prof.high is None:
            side = "0" if prof.low is None else "∞"
            why = f"its profile is flat towards {side}: ΔS < 3.84 up to a factor {100:g}"
            out[la] = why
            if prof.low is None:
                out.update({i: f"{keys[2]} is not determined ({why})" for i in idx[1:3] if free[i]})
    result, sp = _refit(log, result, free, out, linear)
    for name in sp.undetermined:
        out[NAMES.index(name)] = (
            f"the Jacobian's rank is {sp.rank} of {sp.columns}: the log does not see it"
        )
    warnings = []
    corr = sp.correlation()
    model = [i for i, n in enumerate(sp.names) if NAMES.index(n) < N_MODEL]
    for a, i in enumerate(model):
        for j in model[a + 1 :]:
            c = corr[i, j]
            if not np.isfinite(c):
                continue
            pair = f"corr({sp.names[i]}, {sp.names[j]}) = {c:+.4f}"
            if abs(c) >= CORR_OUT:
                for n in (sp.names[i], sp.names[j]):
                    out.setdefault(NAMES.index(n), f"{pair}: not separately determined")
            elif abs(c) >= CORR_WARN:
                warnings.append(pair)
    if any(result.free[i] for i in out if not _carries(i, linear)):  # more to hold: refit
        result, sp = _refit(log, result, free, out, linear)
    if not result.converged:
        warnings.insert(0, (
            f"output error stopped after {result.evaluations} simulations without meeting its "
            "tolerances: the values are its last iterate"
        ))  # fmt: skip
    combinations = []
    for name in linear:
        idx, keys, _ = CHANNELS[name]
        se = sp.se(NAMES[idx[1]]) if NAMES[idx[1]] in sp.names else np.nan
        what, value = f"{keys[0]} + {keys[1]}·{keys[2]}", float(result.p[idx[1]])
        if np.isfinite(se) and se < 0.5 * abs(value):  # else not determined either
            combinations.append((what, value, float(se)))
    values = _values(result, sp, geometry, fixed, out, profiles)
    states = simulate(result.p, log.u, log.h, sensitivities=False)
    return Identification(
        log, geometry, start, result, sp, values, _diagnostics(log, result), profiles,
        combinations, warnings, None if states is None else states[0],
    )  # fmt: skip


def _carries(i: int, linear: list[str]) -> bool:
    """Parameter i is a linear-zone channel's f₁, free to carry f₁ + f₂·α."""
    return any(CHANNELS[name][0][1] == i for name in linear)


def _refit(log: Log, result: Fit, free: np.ndarray, out: dict, linear: list[str]):
    """Output error again with the parameters of ``out`` held (a linear-zone channel's f₂
    at 0, its f₁ free), and the spread of the result."""
    p = result.p.copy()
    held = free.copy()
    for i in out:
        held[i] = _carries(i, linear)
    for name in linear:
        p[CHANNELS[name][0][2]] = 0.0
    refit = fit(log, p, held) if (held != result.free).any() else result
    return refit, spread(refit, NAMES)


def _values(result, sp, geometry, fixed, out, profiles) -> list[Value]:
    values = []
    intervals = {p.name: (p.low, p.high) for p in profiles}
    for key in SHOWN:
        i = FIXABLE[key]
        if key in fixed:
            values.append(Value(key, "fixed", float(fixed[key]), reason="held (--fix)"))
            continue
        if i in out:
            values.append(Value(key, "not identified", reason=out[i]))
            continue
        value = geometry.to_spec(key, result.p[i])
        se_p = sp.se(NAMES[i])
        if key.startswith("robot."):
            se = value * se_p / abs(result.p[i])  # m = 1/(k1·r): δm/m = δk1/k1
        elif key.startswith("friction.alpha"):
            se = value * se_p  # α = e^{ln α}
        else:
            se = se_p
        values.append(Value(key, "identified", float(value), float(se), intervals.get(NAMES[i])))
    return values


def _diagnostics(log: Log, result: Fit) -> list[ChannelDiagnostics]:
    states = simulate(result.p, log.u, log.h, sensitivities=False)
    found = []
    for column, (name, (idx, _, unit)) in zip((3, 4), CHANNELS.items(), strict=True):
        zone = 3.0 / float(np.exp(np.clip(result.p[idx[3]], -50.0, 50.0)))  # α unseen: any
        speed = states[0][:, column] if states is not None else np.zeros(1)
        beyond = (float(np.mean(speed > zone)), float(np.mean(speed < -zone)))
        q = tuple(float(x) for x in np.quantile(speed, (0.05, 0.5, 0.95)))
        found.append(ChannelDiagnostics(name, unit, reversals(speed, zone), beyond, q, zone))
    return found


def reversals(speed: np.ndarray, zone: float) -> int:
    """Times the speed crosses the whole band ±zone, from above +zone to below −zone or back."""
    side = np.where(speed > zone, 1, np.where(speed < -zone, -1, 0))
    side = side[side != 0]
    return int(np.count_nonzero(side[1:] != side[:-1]))
