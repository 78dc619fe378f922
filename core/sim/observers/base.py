"""What an observer's module declares, in one place (docs/design.md §Observers).

An observer sees the measurements z_m = (x_m, y_m), θ_m and the input u, and keeps states of
its own: a tuple of floats that the run's RK4 integrates together with the plant's five.
Its module declares an :class:`Observer`: its spec model, its states and where their initial
values come from, the output fields it fills, its parameters and its compiled functions. The
kernel (``core/sim/kernel.py``), the offline integrator (``core/sim/offline.py``) and
everything that writes or reads a run ask this declaration, and nothing else, about an
observer; ``core/sim/observers/__init__.py`` registers it with one line.

The compiled functions take the observer's parameters ``p`` first (a namedtuple of the
observer's own class: numba specialises every caller per observer by that type, so there is
no dispatch per step), then its state tuple ``o``:

- ``prepare(p, o) -> aux``: what a stage computes once from ``o`` and shares between
  ``estimate``, ``rates`` and ``log`` (cos θ̂, sin θ̂; ``()`` if nothing);
- ``estimate(p, o, aux, m) -> (v̂, ω̂)``, with m = (x_m, y_m, θ_m, cos θ_m, sin θ_m);
- ``rates(p, o, aux, m, v̂, ω̂, tv, tw, u1, u2) -> ȯ``, a tuple as long as ``o``; tv, tw =
  tanh(α̂1·v̂), tanh(α̂2·ω̂) of the friction belief when ``uses_hat_tanh`` says so, else 0;
- ``log(p, o, aux, m, v̂, ω̂, truth, row)``: writes the observer's ``fields`` and the
  estimated pose (``x_est``, ``y_est``, ``theta_est``, which the kernel first sets to the
  measured pose) into the log row; ``truth`` = (x, y, θ, v, ω);
- ``update(p, o, m) -> (o, ok)``, only for a filter that corrects at measurement instants:
  the corrected state (``ok`` false if the correction failed, which ends the run diverged);
- ``transition(p, o, h) -> Φ`` and ``filter_state(p, o) -> (x̂, P)``, only for a filter:
  its mean's transition Jacobian over h and its mean and covariance, what the smoother
  (:mod:`..smoothing`) stores;
- ``measure(p, o, kind, z) -> (o, ok)``, for an observer fed a recording's other
  measurements (:mod:`.measurements`): its state after one sample z = (z0, z1) of the
  measurement of code ``kind`` (wheel speeds, gyro, twist), at that sample's instant.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ...signals import CHANNELS, COMMON_ESTIMATE_FIELDS
from ...spec.fields import ObserverSpec

# Fields some observers fill and others do not: those of the observer's channels beyond
# the estimate v̂, ω̂ and its errors, which every observer has. An observer's absent fields
# (logged as absent, never as NaN) are these less its own.
OBSERVER_TOPICS = tuple(t for t in CHANNELS if t.startswith("/observer/"))


def optional_fields() -> frozenset[str]:
    """The optional fields now: the contract's and those the registered observers declare."""
    return frozenset(
        f for t in OBSERVER_TOPICS for f, _ in CHANNELS[t] if f not in COMMON_ESTIMATE_FIELDS
    )


OPTIONAL_FIELDS = optional_fields()  # the contract's (docs/mcap.md): none declared at import


Measured = tuple[float, float, float]  # x_m, y_m, θ_m
# A Kalman filter's figures and Foxglove plots: v̂, ω̂ with ±2σ over the truth, NIS, NEES.
FILTER_VIEWS = ("filter_sigma", "nis", "nees")


def _never(spec: Any) -> bool:
    return False


def _no_branch(spec: Any) -> float | None:
    return None


def _fine(spec: Any) -> tuple[str, str] | None:
    return None


@dataclass(frozen=True)
class Knob:
    """A setting ``diffobs tune`` may change: its spec keys (several: one value for each),
    and the bounds it searches between (in log space)."""

    keys: tuple[str, ...]
    low: float
    high: float


@dataclass(frozen=True)
class Observer:
    """An observer's declaration (see the module's docstring for the compiled functions).

    ``initial`` maps the keys of the spec's ``initial`` that the observer starts from to
    their pydantic ``(type, Field)``; ``start(spec, first)`` gives its initial state from the
    spec and the first measurement. ``heading_near(spec)`` is the heading near which an
    estimate puts a recording's θ_m on its 2π branch (None: the first sample's branch), for
    an observer whose output sees the branch. ``update_hz(spec)`` is how often a filter
    corrects when the run has no noise draws (with noise: at every draw). ``check(spec)``
    names what makes a valid spec unrunnable for this observer, as (dotted key, reason), or
    None; the spec's validation reports it at that key; ``check_simulated(spec)`` the same
    for what only a simulated run cannot do (a spec for ``diffobs estimate`` is not asked).

    What its run's page and Foxglove layout show beyond the figures every run gets:
    ``figures`` and ``plots``, keys that the reports map to a figure and a Plot panel (a
    filter: ``filter_sigma``, v̂ and ω̂ with ±2σ over the truth, ``nis`` and ``nees`` with
    their χ² bands); ``paper`` marks the paper's observer.

    What it is fed (:mod:`.measurements`' kinds): ``needs``, always; ``uses(spec)``, what
    this spec's configuration adds; ``can_use``, every kind it can take, and
    ``needs_one_of``, of which one is needed at least (a filter must see v).
    """

    kind: str
    spec: type[ObserverSpec]
    states: tuple[str, ...]
    fields: frozenset[str]
    params_type: type
    params: Callable[[Any], tuple]
    start: Callable[[Any, Measured], tuple[float, ...]]
    prepare: Callable
    estimate: Callable
    rates: Callable
    log: Callable
    update: Callable | None = None
    update_hz: Callable[[Any], float] | None = None
    initial: dict[str, tuple[type, Any]] = field(default_factory=dict)
    uses_hat_tanh: Callable[[Any], bool] = _never
    heading_near: Callable[[Any], float | None] = _no_branch
    check: Callable[[Any], tuple[str, str] | None] = _fine
    check_simulated: Callable[[Any], tuple[str, str] | None] = _fine
    measure: Callable | None = None
    transition: Callable | None = None
    filter_state: Callable | None = None
    tunable: tuple[Knob, ...] = ()  # what diffobs tune searches (docs/design.md §Tuning)
    needs: frozenset[str] = frozenset({"pose"})
    uses: Callable[[Any], frozenset[str]] | None = None
    can_use: frozenset[str] = frozenset()
    needs_one_of: frozenset[str] = frozenset()
    summary: str = ""  # one line for reports and `diffobs examples`
    colour: str | None = None  # how comparison pages draw it (None: the palette's next)
    label: str = ""  # its short name in a figure's legend (empty: its kind)
    # What its run's page and Foxglove layout add, by key (reports/ maps the keys to their
    # drawing: docs/design.md §Reports); ``paper``: the paper's observer, whose page alone
    # has eq. (13)'s fitted bound, H_z and the paper's slips.
    figures: tuple[str, ...] = ()
    plots: tuple[str, ...] = ()
    paper: bool = False
    # Output fields of its own, beyond the contract's: name → (topic, unit), the topic one of
    # signals.DECLARABLE_TOPICS. Registering adds each to the row and its channel; its ``log``
    # writes them at the columns signals.COL gives when a run starts (docs/design.md
    # §Declared fields). They count as filled: no need to list them in ``fields``.
    declares: dict[str, tuple[str, str]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        unknown = self.fields - optional_fields() - self.declares.keys()
        if unknown:
            raise ValueError(
                f"observer {self.kind!r} fills fields no channel has: {sorted(unknown)}; "
                f"the optional fields are {sorted(optional_fields())} (a field of its own "
                "is declared in declares)"
            )
        parts = (self.update, self.update_hz, self.transition, self.filter_state)
        if len({part is None for part in parts}) > 1:
            raise ValueError(
                f"observer {self.kind!r}: a filter declares update, update_hz, transition and "
                "filter_state"
            )
        module = sys.modules.get(self.params_type.__module__)
        if getattr(module, self.params_type.__qualname__, None) is not self.params_type:
            raise ValueError(
                f"observer {self.kind!r}: its parameters' class {self.params_type.__qualname__} "
                f"must be {self.params_type.__module__}.{self.params_type.__qualname__}, so "
                "that numba's cache finds it again (name the namedtuple as its variable)"
            )
        annotation = self.spec.model_fields["kind"].annotation
        assert annotation is not None  # a pydantic field is annotated
        kind = annotation.__args__
        if kind != (self.kind,):
            raise ValueError(f"observer {self.kind!r}: its spec's kind is Literal{list(kind)}")

    def used(self, spec: Any) -> frozenset[str]:
        """What a run of ``spec`` with this observer reads: its needs and its configuration's."""
        return self.needs | (self.uses(spec) if self.uses else frozenset())

    def can_feed(self, available: frozenset[str]) -> bool:
        """Whether a recording holding the kinds ``available`` can feed this observer."""
        one_of = not self.needs_one_of or bool(self.needs_one_of & available)
        return self.needs <= available and one_of

    @property
    def absent(self) -> frozenset[str]:
        """The output fields this observer does not fill: a run of it does not log them."""
        return optional_fields() - self.fields - self.declares.keys()

    @property
    def is_filter(self) -> bool:
        return self.update is not None
