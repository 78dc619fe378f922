"""The experiment spec (docs/spec.md) as frozen, self-checking pydantic models.

SI units throughout; each field's description carries its unit and feeds ``diffobs schema``.
Unknown keys, wrong types and non-finite numbers are refused by the model config; ranges by
the field constraints; the timing rules that involve several keys by ``spec.load``.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    WithJsonSchema,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from ..signals import CHANNELS
from .angles import parse_angle

# Keys of an experiment file that describe several runs rather than one (docs/spec.md).
EXPERIMENT_KEYS = ("extends", "variants", "sweep", "monte_carlo")


class Model(BaseModel):
    """Frozen, strict, no unknown keys, no NaN or infinity."""

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True, allow_inf_nan=False)


def _angle(value: object) -> object:
    return parse_angle(value) if isinstance(value, str) else value


Angle = Annotated[
    float,
    BeforeValidator(_angle),
    WithJsonSchema(
        {
            "anyOf": [
                {"type": "number"},
                {"type": "string", "description": "arithmetic on numbers and pi, e.g. -pi/6"},
            ]
        }
    ),
]


def _num(description: str, **bounds: float) -> object:
    return Field(description=description, **bounds)


class Integrator(Model):
    method: Literal["rk4"] = Field("rk4", description="classic fixed-step Runge-Kutta 4")
    dt: float = _num("integration step [s]; noise draws and log ticks must fall on steps", gt=0)


class Log(Model):
    rate_hz: float = _num("message rate of every MCAP channel [Hz]", gt=0)


class Robot(Model):
    mass: float = _num("m, robot mass [kg]", gt=0)
    inertia: float = _num("I, moment of inertia about the vertical axis [kg·m²]", gt=0)
    wheel_radius: float = _num("r, wheel radius [m]", gt=0)
    half_axle: float = _num("R, distance from the centre to each wheel [m]", gt=0)


class Friction(Model):
    fv1: float = _num("viscous coefficient of the linear motion [1/s]", ge=0)
    fv2: float = _num("Coulomb coefficient of the linear motion [m/s²]", ge=0)
    alpha1: float = _num("α1, tanh sharpness of the linear Coulomb term [s/m]", gt=0)
    fw1: float = _num("fω1, viscous coefficient of the rotation [1/s]", ge=0)
    fw2: float = _num("fω2, Coulomb coefficient of the rotation [rad/s²]", ge=0)
    alpha2: float = _num("α2, tanh sharpness of the rotational Coulomb term [s/rad]", gt=0)


def _belief(value: object) -> object:
    if value != "plant" and not isinstance(value, dict):
        raise ValueError(
            f"{value!r} is not accepted; expected 'plant' or a mapping of "
            "fv1, fv2, alpha1, fw1, fw2, alpha2"
        )
    return value


class Observer(Model):
    kind: Literal["immersion-invariance", "finite-difference"] = Field(
        "immersion-invariance",
        description="the paper's observer (Proposition 1), or the baseline that differentiates "
        "the noisy z_m, θ_m through a first-order low-pass of cut-off `cutoff_hz`",
    )
    cutoff_hz: float | None = Field(
        None, gt=0, description="finite-difference only: low-pass cut-off of the derivative [Hz]"
    )
    a1: float = _num("a1, proportional gain of ω̂ = ω_I + a1·θ_m (eq. 11) [1/s]", gt=0)
    a3: float = _num("a3, proportional gain of v̂ = v_I + a3·z_mᵀφ(θ̂) (eq. 11) [1/s]", gt=0)
    lambda5: float = _num("λ5 of k_a (eq. 12), the paper's 'λ' [1/s]", gt=0)
    coulomb: bool = Field(True, description="false: drop the tanh terms from the observer only")
    dynamic_scaling: bool = Field(True, description="false: hold r_v = 1 (no eq. 22)")
    friction: Annotated[Literal["plant"] | Friction, BeforeValidator(_belief)] = Field(
        "plant",
        description="the observer's friction belief: 'plant' (Assumption 1) or its own values",
    )

    @model_validator(mode="after")
    def _cutoff(self) -> Observer:
        if self.kind == "finite-difference" and self.cutoff_hz is None:
            raise PydanticCustomError(
                "missing_cutoff", "finite-difference needs cutoff_hz, the low-pass cut-off [Hz]"
            )
        return self


class PositionFeedback(Model):
    """Section IV-A: u1 = −kx·φ(θ_m)ᵀz_m, u2 = −kc·θ_m; the observer is not in the loop."""

    kind: Literal["position-feedback"]
    kx: float = _num("kx, position gain [1/s²]")
    kc: float = _num("kc, heading gain [1/s²]")


class Target(Model):
    x: float = _num("x_d [m]")
    y: float = _num("y_d [m]")
    theta: Angle = _num("θ_d [rad]")


class Gains(Model):
    p_v: float = _num("p_v, position gain of u1 [1/s²]")
    d_v: float = _num("d_v, damping of u1 [1/s]")
    p_omega: float = _num("p_ω, heading gain of u2 [1/s²]")
    d_omega: float = _num("d_ω, damping of u2 [1/s]")
    K_I: float = _num("K_I, gain of the time-varying term f(t)·φ⊥(θ_m)ᵀz̃ [1/(m·s²)]")


class Excitation(Model):
    """f(t) = A·sin(ω·t + φ), the time-varying term that meets Brockett's condition."""

    kind: Literal["sin"] = "sin"
    amplitude: float = _num("A [1]")
    omega: float = _num("ω [rad/s]")
    phase: Angle = Field(0.0, description="φ [rad]")


class TargetFeedback(Model):
    """Eq. 30 (``output-feedback``, fed v̂, ω̂) or eq. 29 (``state-feedback``, fed v, ω)."""

    kind: Literal["output-feedback", "state-feedback"]
    target: Target
    gains: Gains
    excitation: Excitation
    friction_compensation: bool = Field(
        True, description="add the friction terms of eqs. 29–30 (with the observer's belief)"
    )


Controller = Annotated[PositionFeedback | TargetFeedback, Field(discriminator="kind")]

Target_ = Literal["x", "y", "theta"]


class _NoiseCommon(Model):
    rate_hz: float = _num("rate of new draws, held between them [Hz]", gt=0)
    targets: tuple[Target_, ...] = Field(
        ("x", "y", "theta"),
        min_length=1,
        strict=False,  # a YAML list is the natural way to write it
        description="measured signals the noise is added to: any of x, y, theta",
    )

    @field_validator("targets")
    @classmethod
    def _distinct(cls, targets: tuple[str, ...]) -> tuple[str, ...]:
        if len(set(targets)) != len(targets):
            raise ValueError(f"each target at most once, got {list(targets)}")
        return targets

    shared: bool = Field(True, description="true: one n(t) added to every target, as the paper")


class GaussianNoise(_NoiseCommon):
    kind: Literal["gaussian"]
    std: float = _num("standard deviation [m or rad]", ge=0)


class UniformNoise(_NoiseCommon):
    kind: Literal["uniform"]
    half_width: float = _num("draws are uniform on [−half_width, half_width] [m or rad]", ge=0)


class NoNoise(Model):
    kind: Literal["none"]


Noise = Annotated[GaussianNoise | UniformNoise | NoNoise, Field(discriminator="kind")]


class Initial(Model):
    x: float = _num("x(0) [m]")
    y: float = _num("y(0) [m]")
    theta: Angle = _num("θ(0) [rad]")
    v: float = _num("v(0) [m/s]")
    omega: float = _num("ω(0) [rad/s]")
    v_I: float = _num("v_I(0), observer integral state [m/s]")
    omega_I: float = _num("ω_I(0), observer integral state [rad/s]")
    theta_hat: Angle = _num("θ̂(0) [rad]")
    r_v: float = _num("r_v(0), dynamic scaling; eq. 22 needs r_v(0) > 1 [1]", gt=1)


# observer_error -> /observer/error: how a check names a channel (docs/design.md §Checks).
SIGNAL_TOPICS = {topic.strip("/").replace("/", "_"): topic for topic in CHANNELS}
CHECK_KINDS = ("max_abs", "max_abs_at_least", "rate_at_least", "bounded", "final_below")


class Check(Model):
    """A claim judged on a run while it streams (docs/design.md §Checks); exactly one kind key.

    max_abs: max |s| over [after, before] ≤ value; max_abs_at_least: that max ≥ value (an
    effect must be visible); rate_at_least: the fitted exponential decay rate of |s| over
    [after, before] ≥ value [1/s]; bounded: max |s| over the whole run ≤ value;
    final_below: |s(T)| ≤ value.
    """

    signal: str = Field(
        pattern=r"^[a-z_]+\.[A-Za-z_0-9]+$",
        description="topic without its leading slash, '/' as '_', then the field: "
        "observer_error.v_bar, regulation_error.x_err, robot_state.v",
    )
    name: str | None = Field(None, description="how reports name the check (default: generated)")
    after: float = Field(0.0, ge=0, description="window start [s]")
    before: float | None = Field(None, gt=0, description="window end [s] (default: the run's end)")
    max_abs: float | None = Field(None, ge=0, description="bound on max |s| in the window")
    max_abs_at_least: float | None = Field(
        None, ge=0, description="max |s| in the window must reach this"
    )
    rate_at_least: float | None = Field(
        None, description="least decay rate of |s| in the window [1/s]"
    )
    bounded: float | None = Field(None, ge=0, description="bound on max |s| over the whole run")
    final_below: float | None = Field(None, ge=0, description="bound on |s| at the end")
    variants: tuple[str, ...] | None = Field(
        None, strict=False, description="only for these variants (default: every run)"
    )

    @field_validator("signal")
    @classmethod
    def _known_signal(cls, signal: str) -> str:
        channel, field = signal.split(".", 1)
        topic = SIGNAL_TOPICS.get(channel)
        if topic is None:
            raise ValueError(f"no channel {channel!r}; accepted: {', '.join(SIGNAL_TOPICS)}")
        fields = [f for f, _ in CHANNELS[topic] if f != "t"]
        if field not in fields:
            raise ValueError(f"{topic} has no field {field!r}; accepted: {', '.join(fields)}")
        return signal

    @property
    def topic(self) -> str:
        return SIGNAL_TOPICS[self.signal.split(".", 1)[0]]

    @property
    def field(self) -> str:
        return self.signal.split(".", 1)[1]

    @model_validator(mode="after")
    def _one_kind(self) -> Check:
        given = [k for k in CHECK_KINDS if getattr(self, k) is not None]
        if len(given) != 1:
            raise PydanticCustomError(
                "check_kind",
                "a check needs exactly one of {kinds}, got {given}",
                {"kinds": ", ".join(CHECK_KINDS), "given": ", ".join(given) or "none"},
            )
        if self.before is not None and self.before <= self.after:
            raise PydanticCustomError("check_window", "before must be later than after")
        return self

    @property
    def kind(self) -> str:
        return next(k for k in CHECK_KINDS if getattr(self, k) is not None)

    @property
    def threshold(self) -> float:
        return getattr(self, self.kind)

    @property
    def label(self) -> str:
        if self.name:
            return self.name
        window = f" over [{self.after:g}, {'T' if self.before is None else f'{self.before:g}'}] s"
        return f"{self.signal} {self.kind} {self.threshold:g}" + (
            window if self.kind in ("max_abs", "max_abs_at_least", "rate_at_least") else ""
        )


class Spec(Model):
    """One run of the plant, observer and controller, and the checks it must pass."""

    name: str = Field(pattern=r"^[a-z0-9-]+$", description="names the output file or folder")
    description: str = Field("", description="one line shown in reports")
    duration: float = _num("simulated time [s]", gt=0)
    seed: int = Field(ge=0, description="seed of the numpy Generator every random draw uses")
    integrator: Integrator
    log: Log
    robot: Robot
    friction: Friction
    observer: Observer
    controller: Controller
    noise: Noise
    initial: Initial
    checks: tuple[Check, ...] = Field((), strict=False, description="claims checked after the run")

    @property
    def observer_friction(self) -> Friction:
        """The friction the observer (and the controller's compensation) believes in."""
        return self.friction if self.observer.friction == "plant" else self.observer.friction
