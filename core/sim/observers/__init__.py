"""The observers, one module each, and their registry (docs/design.md §Observers).

Each module declares an :class:`~.base.Observer`; one line below registers it. The spec's
``observer`` is the discriminated union of the registered observers' spec models, and the
kernel, the offline integrator, the writers and the readers of a run consult the
declaration of ``spec.observer.kind`` (:func:`observer_of`) and nothing else.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ...signals import declare_fields
from . import ekf, finite_difference, immersion_invariance, kinematic_ekf, wheel_odometry
from .base import OPTIONAL_FIELDS, Observer

__all__ = ["DEFAULT_KIND", "OBSERVERS", "OPTIONAL_FIELDS", "Observer", "observer_of"]

OBSERVERS: dict[str, Observer] = {}
DEFAULT_KIND = "immersion-invariance"  # a spec's observer that names no kind is the paper's
_BY_PARAMS: dict[type, Observer] = {}
_BY_PARAMS_NAME: dict[str, Observer] = {}
_listeners: list[Callable[[], None]] = []


def register(observer: Observer) -> None:
    """Add ``observer`` to the registry: specs may name its kind from now on."""
    known = OBSERVERS.get(observer.kind)
    if known is not None and known is not observer:
        raise ValueError(f"an observer of kind {observer.kind!r} is registered already")
    name = observer.params_type.__name__
    if _BY_PARAMS_NAME.get(name, observer) is not observer:
        raise ValueError(f"observer {observer.kind!r}: another observer's parameters are {name}")
    for other in OBSERVERS.values():
        for key in observer.initial.keys() & other.initial.keys():
            if observer.initial[key][0] is not other.initial[key][0]:
                raise ValueError(
                    f"observer {observer.kind!r}: initial.{key} is {other.kind!r}'s, of "
                    "another type"
                )
    for other in OBSERVERS.values():
        for field_name in observer.declares.keys() & other.declares.keys():
            if observer.declares[field_name] != other.declares[field_name]:
                topic, unit = other.declares[field_name]
                raise ValueError(
                    f"observer {observer.kind!r}: field {field_name!r} is declared by observer "
                    f"{other.kind!r} already, on {topic} in [{unit}]"
                )
    declare_fields(_declared([*OBSERVERS.values(), observer]))  # before it is registered
    OBSERVERS[observer.kind] = observer
    _BY_PARAMS[observer.params_type] = observer
    _BY_PARAMS_NAME[name] = observer
    for listener in _listeners:
        listener()


def unregister(kind: str) -> None:
    """Remove the observer of ``kind`` (a plug-in tried in one process, such as the tests'
    toy, leaves the shipped registry as it found it)."""
    observer = OBSERVERS.pop(kind)
    _BY_PARAMS.pop(observer.params_type, None)
    _BY_PARAMS_NAME.pop(observer.params_type.__name__, None)
    declare_fields(_declared(OBSERVERS.values()))
    for listener in _listeners:
        listener()


def _declared(observers) -> dict[str, tuple[str, str]]:
    """The fields ``observers`` declare beyond the contract's, in registration order."""
    return {name: where for o in observers for name, where in o.declares.items()}


def on_register(listener: Callable[[], None]) -> None:
    """Call ``listener()`` after every later :func:`register` or :func:`unregister` (the
    spec rebuilds its union)."""
    _listeners.append(listener)


def observer_of(spec: Any) -> Observer:
    """The declaration of ``spec``'s observer."""
    return OBSERVERS[spec.observer.kind]


def observer_labels() -> dict[str, str]:
    """Each registered observer's short name for a legend, by kind (its kind if it has none)."""
    return {kind: o.label or kind for kind, o in OBSERVERS.items()}


def observer_colours() -> dict[str, str]:
    """The colour each registered observer declares, by kind (for comparison pages)."""
    return {kind: o.colour for kind, o in OBSERVERS.items() if o.colour}


def by_params(params: type) -> Observer:
    """The observer whose parameters are of class ``params`` (by name, so that a second
    build of these modules, such as the tests' plain-Python one, finds its own)."""
    observer = _BY_PARAMS.get(params) or _BY_PARAMS_NAME.get(params.__name__)
    if observer is None:
        raise KeyError(f"no registered observer has parameters of class {params.__name__}")
    return observer


register(immersion_invariance.OBSERVER)
register(finite_difference.OBSERVER)
register(ekf.OBSERVER)
register(kinematic_ekf.OBSERVER)
register(wheel_odometry.OBSERVER)
