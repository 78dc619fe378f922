"""A spec's validation error as one message: ``file:line``, the dotted key, what is accepted.

pydantic reports a failure by its own location (with the union tags it adds) and type;
:func:`spec_error` turns the first one into a :class:`SpecError` that names where in the
YAML (or which ``--set``) the value came from, the key as the user wrote it, and the way out.
"""

from __future__ import annotations

import difflib
import math
import typing
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from pydantic import ValidationError

from ..errors import SpecError
from .fields import Model
from .model import DEFAULT_OBSERVER, EXPERIMENT_KEYS, OBSERVERS, Spec, union_members


def spec_error(exc: ValidationError, data: Any, origins: dict, filename: str) -> SpecError:
    """The SpecError of every problem pydantic found in ``data`` (read from ``filename``,
    its keys' places in ``origins``): the first as the error, the others in its ``more``.

    Unknown keys come first, each with the accepted key it most resembles (a typo is why a
    required key is then missing, and that missing key is said with it, not again)."""
    errors = exc.errors(include_url=False)
    # A value that fails every member of a plain union yields one error per member; the
    # member the user evidently meant (a mapping, not the literal 'plant') explains best.
    meant = [e for e in errors if not any("literal[" in str(part) for part in e["loc"])]
    errors = meant or errors
    problems = [_problem(e, data, origins, filename) for e in errors]
    problems = _missing_together(_typos_first(problems, data))
    said = {(p.where, p.key, p.reason): None for p in problems}  # once each, in order
    first, *more = (SpecError(*k) for k in said)
    first.more = more
    return first


@dataclass
class _Problem:
    """One problem of a spec, before it is said: where, the YAML path, pydantic's type."""

    where: str
    path: tuple
    kind: str
    reason: str

    @property
    def key(self) -> str | None:
        return ".".join(str(p) for p in self.path) or None


def _problem(error: Mapping[str, Any], data: Any, origins: dict, filename: str) -> _Problem:
    path = _data_path(error["loc"], data)
    if error["type"] == "observer_initial":  # the key the observer needs, under initial
        path = (*path, error["ctx"]["key"])
    if error["type"] in ("observer_spec", "spec_key"):  # a problem at a key of the spec
        path = tuple(int(p) if p.isdigit() else p for p in error["ctx"]["key"].split("."))
    if error["type"] in ("union_tag_invalid", "union_tag_not_found") and isinstance(
        _at(data, path), dict
    ):
        path = (*path, "kind")
    where = origin_of(origins, path, filename)
    return _Problem(where, path, error["type"], _reason(error, path, data))


def _typos_first(problems: list[_Problem], data: Any) -> list[_Problem]:
    """Unknown keys first, each naming the accepted key it most resembles; a required key
    reported missing beside the unknown key that resembles it is folded into that one."""
    missing = {p.path for p in problems if p.kind == "missing"}
    unknown = [p for p in problems if p.kind == "extra_forbidden"]
    folded: set[tuple] = set()
    for p in unknown:
        parent, name = p.path[:-1], str(p.path[-1])
        absent = [str(m[-1]) for m in missing if m[:-1] == parent]
        guess = _closest(name, absent) or _closest(name, _accepted_keys(parent, data))
        if guess is None:
            continue
        p.reason = f"unknown key; did you mean {guess}?"
        if (*parent, guess) in missing:
            p.reason += f" ({guess} is required and missing)"
            folded.add((*parent, guess))
    rest = [p for p in problems if p.kind != "extra_forbidden" and p.path not in folded]
    return unknown + rest


def _missing_together(problems: list[_Problem]) -> list[_Problem]:
    """The required keys missing from one mapping said in one line, where the first is."""
    out: list[_Problem] = []
    names: dict[tuple, list[str]] = {}  # a mapping's path → the keys missing from it
    for p in problems:
        if p.kind != "missing" or not p.path:
            out.append(p)
            continue
        parent = p.path[:-1]
        if parent not in names:
            names[parent] = []
            out.append(_Problem(p.where, parent, "missing", ""))
        names[parent].append(str(p.path[-1]))
    for p in out:
        if p.kind == "missing" and p.path in names:
            keys = names.pop(p.path)
            if len(keys) == 1:  # said as the key itself
                p.path, p.reason = (*p.path, keys[0]), "required key is missing"
            else:
                p.reason = f"required keys are missing: {', '.join(keys)}"
    return out


def _closest(name: str, candidates: Iterable[str]) -> str | None:
    """The candidate nearest ``name`` as git's "did you mean" picks one: close enough in
    letters to be a typo (difflib's ratio ≥ 0.7), else None."""
    found = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.7)
    return found[0] if found else None


def _data_path(loc: Iterable, data: Any) -> tuple:
    """The YAML path of a pydantic error location, without the union tags pydantic adds."""
    path: list = []
    node = data
    loc = list(loc)
    for i, part in enumerate(loc):
        last = i == len(loc) - 1
        if isinstance(node, dict) and not last and part == node.get("kind") and _is_tag(part):
            continue  # the tag of the mapping's own kind (``excitation``), not a key in it
        if isinstance(node, dict) and part in node:
            path.append(part)
            node = node[part]
        elif isinstance(node, list | tuple) and isinstance(part, int) and part < len(node):
            path.append(part)
            node = node[part]
        elif last or not isinstance(part, str) or not _is_tag(part):
            path.append(part)
            node = None
        # else: a discriminator tag such as 'position-feedback' or 'gaussian'; skip it
    return tuple(path)


_TAGS = {"gaussian", "uniform", "none", "sin", "excitation", "Friction"}


def _is_tag(part: str) -> bool:
    """Pydantic's names for union members ('position-feedback', "literal['plant']", an
    observer's kind)."""
    return part in _TAGS or part in OBSERVERS or "-" in part or "[" in part


def _reason(error: Mapping[str, Any], path: tuple, data: Any) -> str:
    kind = error["type"]
    given = error.get("input")
    if kind == "extra_forbidden":
        accepted = _accepted_keys(path[:-1], data)
        return "unknown key" + (f"; accepted here: {', '.join(accepted)}" if accepted else "")
    if kind == "missing":
        return "required key is missing"
    if kind == "union_tag_invalid":
        tag = given.get("kind") if isinstance(given, dict) else given
        return f"unknown kind {_show(tag)}; accepted: {error['ctx']['expected_tags']}"
    if kind == "union_tag_not_found":
        kinds = _kinds_at(path[:-1])
        return "required key is missing" + (f"; accepted: {', '.join(kinds)}" if kinds else "")
    if kind == "literal_error":
        return f"{_show(given)} is not accepted; expected {error['ctx']['expected']}"
    if kind == "finite_number":
        return f"{_show(given)} is not a finite number"
    if kind in (
        "float_type",
        "int_type",
        "bool_type",
        "string_type",
        "model_type",
        "dict_type",
        "tuple_type",
        "list_type",
        "int_from_float",
    ):
        want = {
            "float_type": "a number",
            "int_type": "a whole number",
            "bool_type": "true or false",
            "string_type": "text",
            "model_type": "a mapping of keys",
            "dict_type": "a mapping",
            "tuple_type": "a list",
            "list_type": "a list",
            "int_from_float": "a whole number",
        }[kind]
        return f"expected {want}, got {_show(given)}"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op = {
            "greater_than": ">",
            "greater_than_equal": "≥",
            "less_than": "<",
            "less_than_equal": "≤",
        }[kind]
        bound = next(iter(error["ctx"].values()))
        return f"must be {op} {bound}, got {_show(given)}"
    if kind == "string_pattern_mismatch":
        return (
            f"{_show(given)} must match {error['ctx']['pattern']} (lower-case letters, digits, -)"
        )
    if kind in (
        "check_kind",
        "check_window",
        "check_plus",
        "observer_initial",
        "observer_spec",
        "spec_key",
    ):
        return error["msg"]
    if kind == "value_error":
        return str(error["ctx"].get("error", error["msg"]))
    return f"{error['msg']} (got {_show(given)})"


def _accepted_keys(path: tuple, data: Any) -> list[str]:
    """Keys the model accepts at ``path`` (for a tagged union: the member ``kind`` picks)."""
    if not path:
        return [*Spec.model_fields, *EXPERIMENT_KEYS]
    models: list[type[Model]] = [Spec]
    node = data
    for part in path:
        fields = [m.model_fields[part] for m in models if part in m.model_fields]
        if not fields:
            return []
        models = union_members(fields[0].annotation)
        node = node.get(part) if isinstance(node, dict) else None
    if len(models) > 1 and isinstance(node, dict):
        kind = node.get("kind", DEFAULT_OBSERVER if path == ("observer",) else None)
        chosen = (
            [m for m in models if kind in typing.get_args(m.model_fields["kind"].annotation)]
            if all("kind" in m.model_fields for m in models)
            else []
        )
        models = chosen or models
    return list(dict.fromkeys(name for m in models for name in m.model_fields))


def _kinds_at(path: tuple) -> list[str]:
    """The accepted values of ``kind`` for the tagged union at ``path``."""
    models: list[type[Model]] = [Spec]
    for part in path:
        fields = [m.model_fields[part] for m in models if part in m.model_fields]
        if not fields:
            return []
        models = union_members(fields[0].annotation)
    return [
        repr(kind)
        for m in models
        if "kind" in m.model_fields
        for kind in typing.get_args(m.model_fields["kind"].annotation)
    ]


def _at(data: Any, path: tuple) -> Any:
    for part in path:
        try:
            data = data[part]
        except (KeyError, IndexError, TypeError):
            return None
    return data


def origin_of(origins: dict, path: tuple, filename: str) -> str:
    for n in range(len(path), -1, -1):
        where = origins.get(tuple(path[:n]))
        if where:
            return where
    return f"{filename}:1"


def _show(value: Any) -> str:
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def kind_of(value: Any) -> str:
    return {
        list: "list",
        str: "string",
        int: "number",
        float: "number",
        bool: "boolean",
        type(None): "null",
    }.get(type(value), type(value).__name__)
