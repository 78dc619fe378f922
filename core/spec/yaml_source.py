"""Read YAML safely and remember the line of every key, so errors can say ``file:line``.

Three departures from PyYAML's YAML 1.1 defaults, all towards what a user means:
``1e-4`` is a float (YAML 1.2; PyYAML would read a string), a key given twice in one
mapping is an error instead of silently keeping the last, and anchors and aliases
(``&name``, ``*name``) are refused before anything is built: a spec has no need for them,
and nested aliases expand exponentially (a few lines can take minutes and gigabytes).
"""

from __future__ import annotations

import re
from typing import Any

import yaml

from ..errors import SpecError

Path = tuple[str | int, ...]


class _Loader(yaml.SafeLoader):
    """SafeLoader that also resolves YAML 1.2 floats such as ``1e-4`` and ``5E3``."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def load_yaml(text: str, filename: str) -> tuple[Any, dict[Path, int]]:
    """Parse one YAML document; return the data and the 1-based line of each key path."""
    _refuse_aliases(text, filename)
    try:
        node = yaml.compose(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        raise SpecError(_where(filename, exc), None, f"not valid YAML: {_problem(exc)}") from None
    if node is None:
        raise SpecError(f"{filename}:1", None, "the file is empty; a spec is a YAML mapping")
    lines: dict[Path, int] = {}
    loader = _Loader("")
    try:
        _record(node, (), lines, filename, loader)
        data = loader.construct_document(node)
    except yaml.YAMLError as exc:
        raise SpecError(_where(filename, exc), None, f"not valid YAML: {_problem(exc)}") from None
    finally:
        loader.dispose()
    return data, lines


def parse_scalar(text: str, where: str = "--set") -> Any:
    """A ``--set`` value read as a YAML scalar or flow collection (``0``, ``true``, ``[1, 2]``)."""
    _refuse_aliases(text, where)
    return yaml.load(text, Loader=_Loader)


def _refuse_aliases(text: str, filename: str) -> None:
    """SpecError at the first anchor or alias, found by PyYAML's event parser (one pass over
    the text, nothing built); a YAML syntax error is left for the loader to report."""
    try:
        for event in yaml.parse(text, Loader=_Loader):
            if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None):
                kind = "alias *" if isinstance(event, yaml.AliasEvent) else "anchor &"
                raise SpecError(
                    f"{filename}:{event.start_mark.line + 1}",
                    None,
                    f"YAML {kind}{event.anchor} is not accepted in a spec: write the value out "
                    "(or share it with `extends:`)",
                )
    except yaml.YAMLError:
        return


def _record(
    node: yaml.Node, path: Path, lines: dict[Path, int], filename: str, loader: _Loader
) -> None:
    lines.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        seen: dict[Any, int] = {}
        for key_node, value_node in node.value:
            # The key as the data will hold it (``1`` an int, ``x`` a str); unhashable keys are
            # left for construct_document to refuse.
            key = (
                loader.construct_object(key_node)
                if isinstance(key_node, yaml.ScalarNode)
                else repr(key_node.start_mark)
            )
            line = key_node.start_mark.line + 1
            if key in seen:
                dotted = ".".join(str(p) for p in (*path, key))
                raise SpecError(
                    f"{filename}:{line}", dotted, f"given twice (first on line {seen[key]})"
                )
            seen[key] = line
            lines[(*path, key)] = line
            _record(value_node, (*path, key), lines, filename, loader)
    elif isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            lines[(*path, index)] = item.start_mark.line + 1
            _record(item, (*path, index), lines, filename, loader)


def _where(filename: str, exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    return f"{filename}:{mark.line + 1}" if mark is not None else filename


def _problem(exc: yaml.YAMLError) -> str:
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    context = getattr(exc, "context", None)
    return f"{problem} ({context})" if context else problem
