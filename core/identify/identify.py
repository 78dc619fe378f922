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

from ..errors import DiffobsError
from . import equation_error
from .log import GridLog
from .output_error import OutputErrorFit, fit
from .trajectory import NAMES, simulate
from .uncertainty import CORR_OUT, CORR_WARN, PROFILE_SPAN, Profile, Spread, profile, spread

N_MODEL = 8  # NAMES[:8] are the model's; the rest, the initial state, are the log's
LINEAR_SHARE = 0.02  # below this share of samples beyond ±3/α: inside the linear zone
MIN_REVERSALS = 2

# The two speed channels, v and ω: their parameter indices (k, f₁, f₂, ln α) and spec keys.
SPEED_CHANNELS = {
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
PARAMETER_UNITS = {
    "robot.mass": "kg", "robot.inertia": "kg·m²", "friction.fv1": "1/s",
    "friction.fv2": "m/s²", "friction.alpha1": "s/m", "friction.fw1": "1/s",
    "friction.fw2": "rad/s²", "friction.alpha2": "s/rad", "initial.x": "m", "initial.y": "m",
    "initial.theta": "rad", "initial.v": "m/s", "initial.omega": "rad/s",
}  # fmt: skip


class FitFailed(DiffobsError):
    """Output error found no parameters whose model can be simulated over the log: the
    identification's failure, not its input's (exit 1, as a diverged run)."""

    exit_code = 1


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
        return PARAMETER_UNITS[self.key]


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
    log: GridLog
    geometry: Geometry
    start: np.ndarray
    result: OutputErrorFit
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
    log: GridLog,
    geometry: Geometry,
    fixed: dict[str, float] | None = None,
    progress: Callable[[str], None] = lambda stage: None,
) -> Identification:
    """Identify the model on ``log``; ``fixed`` holds spec keys at values (``--fix``);
    ``progress`` is told each stage as it starts."""
    fixed = dict(fixed or {})
    progress("equation error (the start)")
    start = equation_error.equation_error_start(log)
    free = np.ones(len(NAMES), bool)
    p = start.copy()
    for key, value in fixed.items():
        p[FIXABLE[key]] = geometry.to_parameter(key, value)
        free[FIXABLE[key]] = False
    progress("output error")
    result = fit(log, p, free)
    if result.diverged:
        raise FitFailed(
            "output error found no fit: the model's pose went non-finite from the equation-"
            f"error start ({log.duration:g} s of log; is it of this model, torques in N·m and "
            "the pose in m and rad?)"
        )
    out: dict[int, str] = {}  # parameter index → why it is not identified
    linear = []  # channels inside the linear zone: f₁ carries f₁ + f₂·α, with f₂ = 0 held
    channels = SPEED_CHANNELS.items()
    for d, (name, (idx, keys, _)) in zip(_diagnostics(log, result), channels, strict=True):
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
    result, profiles = _profiles(log, result, free, out, progress)
    result, sp, warnings = _settle(log, result, free, out, linear)
    if result.diverged:
        raise FitFailed(
            f"output error lost the fit: the model's pose went non-finite ({log.duration:g} s "
            "of log: identification needs tens of seconds, docs/identify.md)"
        )
    quiet = [c for c, floored in zip(("x", "y", "θ"), log.floored, strict=True) if floored]
    if quiet:
        warnings.append(
            f"the pose's {', '.join(quiet)} shows no noise (its second differences are zero): "
            "its weight rests on a floor, and χ²ᵣ and the standard errors on the model's "
            "numerical error alone"
        )
    if not result.converged:
        warnings.insert(0, (
            f"output error stopped after {result.evaluations} simulations without meeting its "
            "tolerances: the values are its last iterate"
        ))  # fmt: skip
    combinations = []
    for name in linear:
        idx, keys, _ = SPEED_CHANNELS[name]
        se = sp.se(NAMES[idx[1]]) if NAMES[idx[1]] in sp.names else np.nan
        what, value = f"{keys[0]} + {keys[1]}·{keys[2]}", float(result.p[idx[1]])
        if np.isfinite(se) and 0 < se < 0.5 * value:  # else not determined either
            combinations.append((what, value, float(se)))
    values = _values(result, sp, geometry, fixed, out, profiles)
    states = simulate(result.p, log.u, log.h, sensitivities=False)
    return Identification(
        log, geometry, start, result, sp, values, _diagnostics(log, result), profiles,
        combinations, warnings, None if states is None else states[0],
    )  # fmt: skip


def _profiles(log, result, free, out, progress):
    """α's profiles (:func:`.uncertainty.profile`) of the channels that leave α to them; a
    flat one puts α (and, flat towards 0, f₁ and f₂) in ``out``. A profile that finds a lower
    S restarts the fit there, and the profiles are taken again around the new fit."""
    for _ in range(3):
        profiles, restarted = [], False
        for idx, keys, _ in SPEED_CHANNELS.values():
            la = idx[3]
            if not free[la] or la in out:
                continue
            first = spread(result, NAMES)
            step = first.se(NAMES[la]) if NAMES[la] in first.names else np.nan
            step = step if np.isfinite(step) and 1e-4 < step < 1.0 else np.log(1.5)
            progress(f"the profile of {keys[2]}")
            prof = profile(log, result, la, NAMES[la], step)
            if prof.lower is not None:  # the fit stopped short of the minimum: go on there
                result, restarted = fit(log, prof.lower.p, result.free), True
                break
            profiles.append(prof)
        if not restarted:
            break
    for prof in profiles:
        la = NAMES.index(prof.name)
        idx, keys, _ = next(c for c in SPEED_CHANNELS.values() if c[0][3] == la)
        if prof.low is None or prof.high is None:
            side = "0" if prof.low is None else "∞"
            why = f"its profile is flat towards {side}: ΔS < 3.84 up to a factor {PROFILE_SPAN:g}"
            out[la] = why
            if prof.low is None:
                out.update({i: f"{keys[2]} is not determined ({why})" for i in idx[1:3] if free[i]})
    return result, profiles


def _settle(log, result, free, out, linear):
    """Refit with ``out`` held, then hold what that fit shows undetermined (rank, |corr| ≥
    0.999 with any other parameter, a gain ≤ 0 or a negative friction coefficient), until
    nothing new is held; the fit, its spread and the correlation warnings."""
    for _ in range(len(NAMES)):
        result, sp = _refit(log, result, free, out, linear)
        new = {NAMES.index(n): f"the Jacobian's rank is {sp.rank} of {sp.columns}: the log "
               "does not see it" for n in sp.undetermined}  # fmt: skip
        corr = sp.correlation()
        warnings = []
        for i, a in enumerate(sp.names):
            for j in range(i + 1, len(sp.names)):
                b, c = sp.names[j], corr[i, j]
                model = [n for n in (a, b) if NAMES.index(n) < N_MODEL]
                if not model or not np.isfinite(c):
                    continue
                pair = f"corr({a}, {b}) = {c:+.4f}"
                if abs(c) >= CORR_OUT:
                    new.update(
                        {NAMES.index(n): f"{pair}: not separately determined" for n in model}
                    )
                elif abs(c) >= CORR_WARN and len(model) == 2:
                    warnings.append(f"{pair} (|corr| ≥ {CORR_WARN}: the two trade off)")
        for i in range(N_MODEL):
            if i in out or i in new or not result.free[i] or _carries(i, linear):
                continue
            value, se = result.p[i], sp.se(NAMES[i])
            gain = i in (0, 4)
            if (value <= 0 if gain else value < 0) and NAMES[i] not in ("ln_alpha1", "ln_alpha2"):
                new[i] = (
                    f"the fit gives {NAMES[i]} = {value:.3g} ± {se:.2g}, "
                    f"{'not positive' if gain else 'negative'}: not a physical value"
                )
        new = {i: why for i, why in new.items() if i not in out}
        if not new:
            return result, sp, warnings
        out.update(new)
    return result, sp, warnings


def _carries(i: int, linear: list[str]) -> bool:
    """Parameter i is a linear-zone channel's f₁, free to carry f₁ + f₂·α."""
    return any(SPEED_CHANNELS[name][0][1] == i for name in linear)


def _refit(log: GridLog, result: OutputErrorFit, free: np.ndarray, out: dict, linear: list[str]):
    """Output error again with the parameters of ``out`` held (a linear-zone channel's f₂
    at 0, its f₁ free), and the spread of the result."""
    p = result.p.copy()
    held = free.copy()
    for i in out:
        held[i] = _carries(i, linear)
    for name in linear:
        p[SPEED_CHANNELS[name][0][2]] = 0.0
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
            se = abs(value * se_p / result.p[i])  # m = 1/(k1·r): δm/m = δk1/k1
        elif key.startswith("friction.alpha"):
            se = value * se_p  # α = e^{ln α}
        else:
            se = se_p
        values.append(Value(key, "identified", float(value), float(se), intervals.get(NAMES[i])))
    return values


def _diagnostics(log: GridLog, result: OutputErrorFit) -> list[ChannelDiagnostics]:
    states = simulate(result.p, log.u, log.h, sensitivities=False)
    found = []
    for column, (name, (idx, _, unit)) in zip((3, 4), SPEED_CHANNELS.items(), strict=True):
        zone = 3.0 / float(np.exp(np.clip(result.p[idx[3]], -50.0, 50.0)))  # α unseen: any
        speed = states[0][:, column] if states is not None else np.zeros(1)
        beyond = (float(np.mean(speed > zone)), float(np.mean(speed < -zone)))
        q = tuple(float(x) for x in np.quantile(speed, (0.05, 0.5, 0.95)))
        found.append(ChannelDiagnostics(name, unit, reversals(speed, zone), beyond, q, zone))  # type: ignore[arg-type]  # q: three
    return found


def reversals(speed: np.ndarray, zone: float) -> int:
    """Times the speed crosses the whole band ±zone, from above +zone to below −zone or back."""
    side = np.where(speed > zone, 1, np.where(speed < -zone, -1, 0))
    side = side[side != 0]
    return int(np.count_nonzero(side[1:] != side[:-1]))
