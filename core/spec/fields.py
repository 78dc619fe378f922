"""The pieces a spec's models are built of: the strict base model, angles, numbers with a
unit, and the friction coefficients (the plant's, and an observer's belief).

They live apart from :mod:`.model` because each observer's module
(``core/sim/observers/``) declares its own spec model with them, and :mod:`.model`
assembles the spec from those declarations.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, WithJsonSchema

from .angles import parse_angle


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


def num(description: str, **bounds: float) -> Any:
    """A number's field: its description (with its unit, for ``diffobs schema``) and bounds."""
    return Field(description=description, **bounds)  # type: ignore[call-overload]  # ge, gt…


class Friction(Model):
    fv1: float = num("viscous coefficient of the linear motion [1/s]", ge=0)
    fv2: float = num("Coulomb coefficient of the linear motion [m/s²]", ge=0)
    alpha1: float = num("α1, tanh sharpness of the linear Coulomb term [s/m]", gt=0)
    fw1: float = num("fω1, viscous coefficient of the rotation [1/s]", ge=0)
    fw2: float = num("fω2, Coulomb coefficient of the rotation [rad/s²]", ge=0)
    alpha2: float = num("α2, tanh sharpness of the rotational Coulomb term [s/rad]", gt=0)


def _belief(value: object) -> object:
    if value != "plant" and not isinstance(value, dict | Friction):
        raise ValueError(
            f"{value!r} is not accepted; expected 'plant' or a mapping of "
            "fv1, fv2, alpha1, fw1, fw2, alpha2"
        )
    return value


FrictionBelief = Annotated[Literal["plant"] | Friction, BeforeValidator(_belief)]
"""An observer's friction belief: ``plant`` (Assumption 1: the friction is known) or its own
coefficients (the friction ablations)."""


def belief_field() -> Any:
    return Field(
        "plant",
        description="the observer's friction belief: 'plant' (Assumption 1) or its own values",
    )


class InitialEstimate(Model):
    """v̂(0), ω̂(0): where an observer's velocity estimate starts (docs/design.md §Observers)."""

    v: float = num("v̂(0) [m/s]")
    omega: float = num("ω̂(0) [rad/s]")


def initial_estimate_field() -> Any:
    """An observer's optional ``initial_estimate``: its states then start where v̂(0), ω̂(0)
    take these values, at the first measurement (the studies' common start)."""
    return Field(
        None,
        description="v̂(0), ω̂(0): the states start so that the estimate begins here, at the "
        "first measurement (default: the observer's own start)",
    )


class ObserverSpec(Model):
    """The spec of one observer: its ``kind`` and its own keys. Each observer's module
    declares a subclass whose ``kind`` is a one-value ``Literal``; an observer with a
    friction belief names it ``friction`` (:data:`FrictionBelief`), which the controllers'
    friction compensation also reads (docs/design.md §Decisions)."""

    kind: str
