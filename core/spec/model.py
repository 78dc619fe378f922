"""The experiment spec (docs/spec.md) as frozen, self-checking pydantic models.

SI units throughout; each field's description carries its unit and feeds ``diffobs schema``.
Unknown keys, wrong types and non-finite numbers are refused by the model config; ranges by
the field constraints; the timing rules that involve several keys by ``spec.load``.
"""

from __future__ import annotations

import math
import typing
from typing import Annotated, Any, Literal, Union

from pydantic import (
    Discriminator,
    Field,
    Tag,
    ValidationInfo,
    create_model,
    field_validator,
    model_validator,
)
from pydantic.fields import FieldInfo
from pydantic_core import PydanticCustomError

from ..sim.observers import DEFAULT_KIND, OBSERVERS, observer_of, on_register
from .checks import Check, spec_number
from .diagnostics import Diagnostics
from .excitation import ExcitationController
from .fields import Angle, Friction, Model, ObserverSpec
from .fields import num as _num
from .sensors import Sensors

__all__ = ["OBSERVERS", "Angle", "Friction", "Model", "ObserverSpec", "Spec", "observer_of"]

DEFAULT_OBSERVER = DEFAULT_KIND

# Keys of an experiment file that describe several runs rather than one (docs/spec.md).
EXPERIMENT_KEYS = ("extends", "variants", "sweep", "monte_carlo", "tradeoff")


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


def _observer_kind(value: Any) -> str | None:
    """The union member of an observer mapping: its ``kind``, the paper's if it names none."""
    if isinstance(value, dict):
        return value.get("kind", DEFAULT_KIND)
    return getattr(value, "kind", None)


def observer_type() -> Any:
    """The spec's ``observer``: the discriminated union of the registered observers' spec
    models (core/sim/observers/), on ``kind``."""
    members = tuple(Annotated[o.spec, Tag(k)] for k, o in OBSERVERS.items())
    return Annotated[Union[members], Discriminator(_observer_kind)]  # noqa: UP007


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


Controller = Annotated[
    PositionFeedback | TargetFeedback | ExcitationController, Field(discriminator="kind")
]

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

    @property
    def sigma(self) -> float:
        """The standard deviation of a draw."""
        return self.std


class UniformNoise(_NoiseCommon):
    kind: Literal["uniform"]
    half_width: float = _num("draws are uniform on [−half_width, half_width] [m or rad]", ge=0)

    @property
    def sigma(self) -> float:
        """The standard deviation of a draw, half_width/√3."""
        return self.half_width / math.sqrt(3.0)


class NoNoise(Model):
    kind: Literal["none"]


Noise = Annotated[GaussianNoise | UniformNoise | NoNoise, Field(discriminator="kind")]


class PlantInitial(Model):
    x: float = _num("x(0) [m]")
    y: float = _num("y(0) [m]")
    theta: Angle = _num("θ(0) [rad]")
    v: float = _num("v(0) [m/s]")
    omega: float = _num("ω(0) [rad/s]")


def initial_type() -> type[PlantInitial]:
    """The spec's ``initial``: the plant's five, then the keys each registered observer
    starts from, each optional here (the spec's observer requires its own,
    :meth:`Spec._observer_initial`)."""
    fields: dict[str, Any] = {}
    users: dict[str, list[str]] = {}
    for observer in OBSERVERS.values():
        for key, (kind, info) in observer.initial.items():
            users.setdefault(key, []).append(observer.kind)
            fields.setdefault(key, (kind, info))
    for key, (kind, info) in fields.items():
        needed = f"; required by the {' and '.join(users[key])} observer"
        description = (info.description or key) + needed
        optional = FieldInfo.merge_field_infos(info, default=None, description=description)
        fields[key] = (kind | None, optional)
    return create_model("Initial", __base__=PlantInitial, **fields)


if typing.TYPE_CHECKING:  # built from the registry at import: to mypy, the models they extend
    Initial = PlantInitial
    ObserverUnion = ObserverSpec
else:
    Initial = initial_type()
    ObserverUnion = observer_type()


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
    observer: ObserverUnion
    controller: Controller
    noise: Noise
    initial: Initial
    sensors: Sensors = Field(Sensors(), description="simulated wheel encoders and gyro")
    diagnostics: Diagnostics = Field(
        Diagnostics(), description="the truth-free diagnostics' pose prediction horizons"
    )
    checks: tuple[Check, ...] = Field((), strict=False, description="claims checked after the run")

    @field_validator("initial")
    @classmethod
    def _observer_initial(cls, initial: Model, info: ValidationInfo) -> Model:
        """The keys of ``initial`` that the spec's observer starts from are required."""
        observer = info.data.get("observer")
        if observer is None:  # the observer itself is wrong: that error is reported
            return initial
        for key in OBSERVERS[observer.kind].initial:
            if getattr(initial, key, None) is None:
                raise PydanticCustomError(
                    "observer_initial",
                    "required key is missing: the {kind} observer starts from it",
                    {"kind": observer.kind, "key": key},
                )
        return initial

    @model_validator(mode="after")
    def _observer_can_run(self, info: ValidationInfo) -> Spec:
        """The observer's own refusals, and unless the spec is for a recording (validation
        context ``recording``) those of a simulated run."""
        declared = OBSERVERS[self.observer.kind]
        problem = declared.check(self)
        if problem is None and not (info.context or {}).get("recording"):
            problem = declared.check_simulated(self)
        if problem is not None:
            key, reason = problem
            raise PydanticCustomError("observer_spec", "{reason}", {"key": key, "reason": reason})
        return self

    @model_validator(mode="after")
    def _check_scales(self) -> Spec:
        """A check's ``per`` names a number of this spec."""
        for i, check in enumerate(self.checks):
            if check.per is not None and spec_number(self, check.per) is None:
                raise PydanticCustomError(
                    "spec_key",
                    "{per} is not a number of this spec; accepted: a dotted key whose value "
                    "is a number, such as noise.std or friction.c_v",
                    {"key": f"checks.{i}.per", "per": check.per},
                )
        return self

    @property
    def observer_friction(self) -> Friction:
        """The friction the observer (and the controller's compensation) believes in: its
        ``friction``, the plant's if it has none or says ``plant``."""
        belief = getattr(self.observer, "friction", "plant")
        return self.friction if belief == "plant" else belief  # type: ignore[return-value]  # a Friction


def kind_keys(key: str, kind: Any) -> set[str] | None:
    """The keys that the member of kind ``kind`` of the tagged union ``Spec.<key>``
    accepts (``observer``, ``controller``, ``noise``); None if no member has that kind."""
    annotation = Spec.model_fields[key].annotation
    for member in union_members(annotation):
        literal = member.model_fields["kind"].annotation
        if kind in getattr(literal, "__args__", ()):
            return set(member.model_fields)
    return None


def union_members(annotation: Any) -> list[type[Model]]:
    """The models an annotation names: itself, or the members of a (tagged) union."""
    if isinstance(annotation, type) and issubclass(annotation, Model):
        return [annotation]
    return [m for arg in typing.get_args(annotation) for m in union_members(arg)]


def _rebuild() -> None:
    """Assemble ``observer`` and ``initial`` again from the registry (a new observer)."""
    global Initial, ObserverUnion
    Initial, ObserverUnion = initial_type(), observer_type()
    fields = Spec.__pydantic_fields__
    fields["observer"] = FieldInfo.from_annotation(ObserverUnion)
    fields["initial"] = FieldInfo.from_annotation(Initial)
    Spec.model_rebuild(force=True)


on_register(_rebuild)
