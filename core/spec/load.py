"""Load a spec file: YAML → ``--set`` patches → strict validation → timing rules.

Every failure is a :class:`SpecError` whose message starts with ``file:line`` (or the
``--set`` option it came from), names the dotted key and says what would be accepted.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from ..errors import SpecError
from .messages import kind_of, origin_of, spec_error
from .model import DEFAULT_OBSERVER, EXPERIMENT_KEYS, PlantInitial, Spec, kind_keys, observer_of
from .yaml_source import load_yaml, parse_scalar

_MAX_SPEC_BYTES = 1 << 20  # a spec is a page of YAML; a megabyte is certainly something else


_MAX_EXTENDS = 8


@dataclass(frozen=True)
class LoadedSpec:
    """A validated spec with what it came from (its text for the MCAP attachment)."""

    spec: Spec
    path: Path
    text: str
    overrides: tuple[str, ...] = ()
    sources: tuple[tuple[str, str], ...] = ()  # (file name, text) of every file, extends first
    notes: tuple[str, ...] = ()  # what the spec gives and the run does not use


@dataclass
class Document:
    """A spec file read and merged with what it extends, ``--set`` patches applied."""

    path: Path
    text: str
    data: dict
    origins: dict[tuple, str]
    sources: list[tuple[str, str]]


def load_spec(
    path: str | Path, overrides: Sequence[str] = (), recording: bool = False
) -> LoadedSpec:
    """Read, patch with ``--set KEY=VALUE`` strings, and validate the one-run spec at ``path``
    (``recording``: for ``diffobs estimate`` or ``identify``, which do not simulate it)."""
    document = read_document(path, overrides)
    for key in EXPERIMENT_KEYS[1:]:
        if key in document.data:
            raise SpecError(
                document.origins.get((key,), str(document.path)),
                key,
                "describes several runs; load it with load_experiment (diffobs run does)",
            )
    spec = validate(document.data, document.origins, str(document.path), recording)
    return LoadedSpec(
        spec=spec,
        path=document.path,
        text=document.text,
        overrides=tuple(overrides),
        sources=tuple(document.sources),
        notes=unused_notes(spec, document.data),
    )


def unused_notes(spec: Spec, data: dict) -> tuple[str, ...]:
    """One note naming the keys of ``initial`` that another observer starts from and this
    spec's does not (a spec switched between observers keeps them; they are not errors)."""
    own = set(PlantInitial.model_fields) | set(observer_of(spec).initial)
    initial = data.get("initial")
    given = initial if isinstance(initial, dict) else {}
    unused = [f"initial.{key}" for key in given if key not in own]
    if not unused:
        return ()
    return (f"{', '.join(unused)}: not used by the {spec.observer.kind} observer",)


def read_document(path: str | Path, overrides: Sequence[str] = (), _depth: int = 0) -> Document:
    """The file's mapping merged over the file it ``extends`` (recursively), then ``--set``.

    A name that is no file but a shipped spec's (``paper_open_loop.yaml``) is that spec, as
    on the command line."""
    path = Path(path)
    if _depth == 0 and not path.exists() and path.name == str(path):
        from .examples import example_path

        path = example_path(path.name) or path
    text = read_spec_text(path)
    data, lines = load_yaml(text, str(path))
    if not isinstance(data, dict):
        reason = f"a spec is a YAML mapping of keys, not a {kind_of(data)}"
        raise SpecError(f"{path}:1", None, reason)
    # One string per line, shared by the keys and list items on it: a flow list of a sweep's
    # values is one line, and the document a cluster's workers receive holds it once.
    at_line: dict[int, str] = {}
    origins = {key: at_line.setdefault(line, f"{path}:{line}") for key, line in lines.items()}
    sources = [(path.name, text)]
    if "extends" in data:
        parent = data.pop("extends")
        where = origins[("extends",)]
        if not isinstance(parent, str) or not parent:
            raise SpecError(where, "extends", "expected the path of another spec file")
        if _depth >= _MAX_EXTENDS:
            raise SpecError(where, "extends", f"more than {_MAX_EXTENDS} levels (a cycle?)")
        base = read_document(_extended(path, parent, where), (), _depth + 1)
        data = deep_merge(base.data, data)
        origins = {**base.origins, **origins}
        sources = base.sources + sources
    for item in overrides:
        key, value = parse_override(item)
        keys = tuple(key.split("."))
        if switch_kind(data, key, value):  # what the mapping lacks is the --set's doing
            origins = _override_origin(origins, keys[:1], f"--set {item}")
        set_dotted(data, key, value, where=f"--set {item}")
        origins = _override_origin(origins, keys, f"--set {item}")
    return Document(path, text, data, origins, sources)


def _extended(path: Path, parent: str, where: str) -> Path:
    """The file ``extends: parent`` names: beside the extending file, else a shipped spec of
    that name (as the CLI resolves a spec's name); else the extending line is refused."""
    beside = path.parent / parent
    if beside.exists():
        return beside
    from .examples import example_path

    shipped = example_path(Path(parent).name) if Path(parent).name == parent else None
    if shipped is None:
        raise SpecError(
            where, "extends",
            f"no such file {parent!r} beside {path.name} ({beside}), nor a shipped spec of that "
            "name (diffobs examples lists them)",
        )  # fmt: skip
    return shipped


def _override_origin(origins: dict[tuple, str], prefix: tuple, where: str) -> dict[tuple, str]:
    """``origins`` with ``prefix`` (and the mappings above it that no file gave) from the
    ``--set`` at ``where``: an error at any of them names the --set, not a line."""
    kept = {k: v for k, v in origins.items() if k[: len(prefix)] != prefix}
    kept[prefix] = where
    for n in range(1, len(prefix)):
        kept.setdefault(prefix[:n], where)
    return kept


def read_spec_text(path: Path) -> str:
    if not path.exists():
        raise SpecError(str(path), None, "no such file")
    if path.is_dir():
        raise SpecError(str(path), None, "is a directory; give a .yaml spec file")
    if not path.is_file():
        raise SpecError(str(path), None, "not a regular file; give a .yaml spec file")
    try:
        with open(path, "rb") as stream:
            raw = stream.read(_MAX_SPEC_BYTES + 1)
    except OSError as exc:
        raise SpecError(str(path), None, f"cannot be read: {exc.strerror or exc}") from None
    if len(raw) > _MAX_SPEC_BYTES:
        raise SpecError(str(path), None, "larger than 1 MiB; a spec is a short YAML file")
    nul = raw.find(b"\x00")
    if nul >= 0:
        line = raw[:nul].count(b"\n") + 1
        raise SpecError(f"{path}:{line}", None, "contains NUL bytes; a spec is a YAML text file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise SpecError(
            f"{path}:{line}", None, "not UTF-8 text (a binary file?); a spec is YAML"
        ) from None
    return text


def parse_override(item: str) -> tuple[str, Any]:
    """``"noise.std=0"`` → ``("noise.std", 0)``; the value is read as YAML."""
    key, sep, raw = item.partition("=")
    key = key.strip()
    if not sep or not key or any(not part for part in key.split(".")):
        raise SpecError(
            f"--set {item}", None, "expected KEY=VALUE with a dotted key, e.g. noise.std=0"
        )
    try:
        value = parse_scalar(raw, f"--set {item}")
    except SpecError:
        raise
    except Exception:  # any YAML failure is the same user error
        raise SpecError(
            f"--set {item}", key, f"cannot read {raw!r} as a value (a number, true/false, text)"
        ) from None
    return key, value


def set_dotted(data: dict, key: str, value: Any, where: str) -> None:
    """Patch ``data`` in place at a dotted key; intermediate mappings must exist or be made."""
    parts = key.split(".")
    node = data
    for depth, part in enumerate(parts[:-1]):
        child = node.get(part)
        if child is None:
            child = node[part] = {}
        if not isinstance(child, dict):
            prefix = ".".join(parts[: depth + 1])
            raise SpecError(where, key, f"{prefix} is {child!r}, not a mapping with keys")
        node = child
    node[parts[-1]] = value


def patched(data: dict, key: str, value: Any, where: str) -> dict:
    """A copy of ``data`` patched at a dotted key (:func:`set_dotted`): the mappings on the
    key's path are copied, everything else is shared with ``data`` (so the plan of a
    1000-run Monte Carlo does not deep-copy the spec 1000 times)."""
    out = node = dict(data)
    for part in key.split(".")[:-1]:
        child = node.get(part)
        if not isinstance(child, dict):
            break  # set_dotted makes the missing mappings, or refuses a non-mapping
        node[part] = node = dict(child)
    set_dotted(out, key, value, where)
    return out


# Mappings that are tagged unions on ``kind``.
_TAGGED = {("noise",), ("controller",), ("observer",)}


def switch_kind(data: dict, key: str, value: Any) -> bool:
    """``--set observer.kind=…`` (or ``noise.kind``, ``controller.kind``) naming another kind
    keeps only the keys of that mapping that the new kind accepts (:func:`for_kind`); later
    ``--set`` add the new kind's own keys. True if it switched."""
    parts = tuple(key.split("."))
    if len(parts) == 2 and parts[1] == "kind" and parts[:1] in _TAGGED:
        current = data.get(parts[0])
        if isinstance(current, dict) and _kind(current, parts[:1]) != value:
            data[parts[0]] = for_kind(current, parts[:1], value)
            return True
    return False


def for_kind(mapping: dict, path: tuple, kind: Any) -> dict:
    """The keys of the tagged ``mapping`` at ``path`` that a member of kind ``kind`` accepts
    (all of them if there is no such kind: validation then names it)."""
    accepted = kind_keys(path[0], kind)
    if accepted is None:
        return dict(mapping)
    return {k: v for k, v in mapping.items() if k in accepted}


def _kind(mapping: dict, path: tuple) -> Any:
    """The ``kind`` of a tagged mapping; an observer that names none is the paper's."""
    return mapping.get("kind", DEFAULT_OBSERVER if path == ("observer",) else None)


def deep_merge(base: dict, patch: dict, _path: tuple = ()) -> dict:
    """A copy of ``base`` with ``patch`` laid over it (mappings merge, anything else replaces).

    ``noise``, ``controller`` and ``observer`` are tagged unions: a patch that names a
    different ``kind`` first drops the keys that kind does not accept, so ``noise: {kind:
    none}`` over a Gaussian noise drops its ``std`` and rates, and ``observer: {kind:
    finite-difference, cutoff_hz: 20}`` over the paper's observer drops its gains.
    """
    out = copy.deepcopy(base)
    for key, value in patch.items():
        other, path = out.get(key), (*_path, key)
        if isinstance(value, dict) and isinstance(other, dict):
            if path in _TAGGED and value.get("kind", _kind(other, path)) != _kind(other, path):
                other = for_kind(other, path, value["kind"])
            out[key] = deep_merge(other, value, path)
        else:
            out[key] = copy.deepcopy(value)
    return out


def validate(data: dict, origins: dict[tuple, str], filename: str, recording: bool = False) -> Spec:
    """Validate plain data into a :class:`Spec`, turning the first problem into a SpecError
    (``recording``: a simulated run's refusals do not apply)."""
    try:
        spec = Spec.model_validate(data, context={"recording": recording})
    except ValidationError as exc:
        raise spec_error(exc, data, origins, filename) from None
    check_timing(spec, origins, filename)
    return spec


def check_timing(spec: Spec, origins: dict[tuple, str], filename: str) -> None:
    """Noise draws, log ticks and the end of the run must all fall on integration steps."""
    dt = spec.integrator.dt

    def fail(path: tuple, reason: str) -> None:
        raise SpecError(origin_of(origins, path, filename), ".".join(path), reason)

    dt_ns = dt * 1e9
    if not 1 <= dt_ns <= 1e18 or abs(dt_ns - round(dt_ns)) > 1e-6 * dt_ns:
        fail(
            ("integrator", "dt"),
            f"{dt!r} s is not a whole number of nanoseconds from 1 ns to 1e9 s",
        )
    if not _whole(_per_step(dt, spec.log.rate_hz)):
        fail(
            ("log", "rate_hz"),
            f"{spec.log.rate_hz!r} Hz does not fit the step dt = {dt!r} s: 1/(dt·rate) must be "
            f"a whole number, e.g. {_fitting_rates(dt)}",
        )
    if spec.noise.kind != "none" and not _whole(_per_step(dt, spec.noise.rate_hz)):
        fail(
            ("noise", "rate_hz"),
            f"{spec.noise.rate_hz!r} Hz does not fit the step dt = {dt!r} s: 1/(dt·rate) must be "
            f"a whole number, e.g. {_fitting_rates(dt)}",
        )
    for name in ("wheel_encoders", "gyro"):
        sensor = getattr(spec.sensors, name)
        if sensor is not None and not _whole(spec.log.rate_hz / sensor.rate_hz):
            fail(
                ("sensors", name, "rate_hz"),
                f"{sensor.rate_hz!r} Hz must divide the log rate ({spec.log.rate_hz!r} Hz): each "
                "sample is logged at a log tick",
            )
    period = 1.0 / spec.log.rate_hz
    if not _whole(spec.duration / period):
        fail(
            ("duration",),
            f"{spec.duration!r} s is not a whole number of log periods ({period!r} s at "
            f"log.rate_hz = {spec.log.rate_hz!r})",
        )
    if spec.duration / dt > 1e10:
        fail(("duration",), f"{spec.duration!r} s at dt = {dt!r} s is more than 1e10 steps")
    if spec.controller.kind == "excitation":
        hi = spec.controller.band_hz[1]
        if not hi < spec.log.rate_hz / 2:
            fail(
                ("controller", "band_hz"),
                f"hi = {hi!r} Hz must be below half the log rate ({spec.log.rate_hz!r} Hz) so "
                "that the log resolves u1 and u2",
            )
        if not hi * dt <= EXCITATION_STEPS:
            fail(
                ("controller", "band_hz"),
                f"hi = {hi!r} Hz must be well below 1/dt: at most {EXCITATION_STEPS!r}/dt = "
                f"{EXCITATION_STEPS / dt:g} Hz (at least {1 / EXCITATION_STEPS:g} RK4 steps a "
                "period of the fastest line)",
            )


# The excitation's fastest line has at least 1/EXCITATION_STEPS steps a period: RK4's relative
# error on it, of the order (2π·hi·dt)⁴, stays below (2π/100)⁴ ≈ 2e-5 (docs/design.md
# §Controllers).
EXCITATION_STEPS = 0.01


def _per_step(dt: float, rate_hz: float) -> float:
    """Steps per period, 1/(dt·rate); inf where dt·rate underflows to 0 (rate 1e-320 Hz)."""
    product = dt * rate_hz
    return 1.0 / product if product > 0 else math.inf


def _whole(x: float) -> bool:
    """x is a whole number ≥ 1 (to 1e-9); never for inf or NaN (a rate of 1e-313 Hz makes
    1/(dt·rate) overflow)."""
    return math.isfinite(x) and round(x) >= 1 and abs(x - round(x)) <= 1e-9 * max(1.0, abs(x))


def _fitting_rates(dt: float) -> str:
    steps = [n for n in (1, 2, 5, 10, 20, 100) if _whole(_per_step(dt, 1.0 / (n * dt)))]
    return ", ".join(f"{1.0 / (n * dt):g}" for n in steps[:4]) + " Hz"
