"""A spec's validation error as one message: ``file:line``, the dotted key, what is accepted.

pydantic reports a failure by its own location (with the union tags it adds) and type;
:func:`spec_error` turns the first one into a :class:`SpecError` that names where in the
YAML (or which ``--set``) the value came from, the key as the user wrote it, and the way out.
"""

from __future__ import annotations

import math
import typing
from collections.abc import Iterable
from typing import Any

from pydantic import BaseModel, ValidationError

from ..errors import SpecError
from .model import DEFAULT_OBSERVER, EXPERIMENT_KEYS, OBSERVERS, Spec, union_members


def spec_error(exc: ValidationError, data: Any, origins: dict, filename: str) -> SpecError:
    """The SpecError of the first problem pydantic found in ``data`` (read from ``filename``,
    its keys' places in ``origins``), with a count of the others."""
    errors = exc.errors(include_url=False)
    # A value that fails every member of a plain union yields one error per member; the
    # member the user evidently meant (a mapping, not the literal 'plant') explains best.
    meant = [e for e in errors if not any("literal[" in str(part) for part in e["loc"])]
    errors = meant or errors
    first = errors[0]
    path = _data_path(first["loc"], data)
    if first["type"] == "observer_initial":  # the key the observer needs, under initial
        path = (*path, first["ctx"]["key"])
    if first["type"] == "observer_spec":  # a spec the observer cannot run, at its key
        path = tuple(first["ctx"]["key"].split("."))
    if first["type"] in ("union_tag_invalid", "union_tag_not_found") and isinstance(
        _at(data, path), dict
    ):
        path = (*path, "kind")
    key = ".".join(str(p) for p in path) or None
    reason = _reason(first, path, data)
    if len(errors) > 1:
        reason += f" (and {len(errors) - 1} more problem{'s' if len(errors) > 2 else ''})"
    return SpecError(origin_of(origins, path, filename), key, reason)


def _data_path(loc: Iterable, data: Any) -> tuple:
    """The YAML path of a pydantic error location, without the union tags pydantic adds."""
    path: list = []
    node = data
    loc = list(loc)
    for i, part in enumerate(loc):
        last = i == len(loc) - 1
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


_TAGS = {"gaussian", "uniform", "none", "sin", "Friction"}


def _is_tag(part: str) -> bool:
    """Pydantic's names for union members ('position-feedback', "literal['plant']", an
    observer's kind)."""
    return part in _TAGS or part in OBSERVERS or "-" in part or "[" in part


def _reason(error: dict, path: tuple, data: Any) -> str:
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
    if kind in ("check_kind", "check_window", "observer_initial", "observer_spec"):
        return error["msg"]
    if kind == "value_error":
        return str(error["ctx"].get("error", error["msg"]))
    return f"{error['msg']} (got {_show(given)})"


def _accepted_keys(path: tuple, data: Any) -> list[str]:
    """Keys the model accepts at ``path`` (for a tagged union: the member ``kind`` picks)."""
    if not path:
        return [*Spec.model_fields, *EXPERIMENT_KEYS]
    models: list[type[BaseModel]] = [Spec]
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
    models: list[type[BaseModel]] = [Spec]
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
