"""The values a spec marks ``# chosen`` (those the paper does not give), as a run used them.

A line marked chosen names a key of its file (``noise: {kind: gaussian, std: 0.01, …}``);
the Notes show that key's value in the run's resolved spec, so a run made with
``--set noise.std=0``, a variant or a sweep point shows its own value, and the line as
written beside it when the two differ. A line inside ``variants:`` concerns that variant's
runs only. An estimate leaves out what it did not use (its duration, seed, noise,
controller and initial state come from the recording); a Monte Carlo file says which of
the keys its runs drew.
"""

from __future__ import annotations

import copy
import functools
import re
from collections.abc import Iterator
from dataclasses import dataclass

import yaml

from ..read.describe import varied_draws
from ..read.runfile import RunFile

_CHOSEN = re.compile(r"#.*\bchosen\b", re.I)
AS_WRITTEN = ("sweep", "monte_carlo", "checks", "extends", "name", "description")


@dataclass(frozen=True)
class ChosenValue:
    file: str  # the spec file that marks it
    text: str  # "key: value" as the run used it
    written: str | None = None  # the line as the file writes it, when the run used another
    note: str | None = None  # e.g. the draw of a Monte Carlo's varied key


LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml's, where PyYAML has it


@functools.lru_cache(maxsize=64)
def _parsed(source: str) -> tuple[object, dict]:
    """A spec file's document and the key path of each line: once per text, since the runs
    of an experiment share their spec files (a comparison page reads them for every run)."""
    try:
        return yaml.load(source, Loader=LOADER), _line_paths(yaml.compose(source, Loader=LOADER))
    except yaml.YAMLError:
        return None, {}


def chosen_values(run: RunFile) -> list[ChosenValue]:
    """Every ``# chosen`` line of the run's spec files, with the value the run used."""
    variant = run.spec_record.get("variant", "base")
    unused = _unused(run)
    varied = varied_draws(run)
    out = []
    for name, source in run.sources:
        document, paths = _parsed(source)
        document = copy.deepcopy(document)
        for line, written in _marked(source):
            path = paths.get(line)
            if path is None or not isinstance(document, dict):
                out.append(ChosenValue(name, written))
                continue
            if path[0] == "variants":
                if len(path) < 2 or path[1] != variant:
                    continue  # another variant's choice
                patch, path = _get(document, path), path[2:]
                pairs = list(_leaves(patch, ())) if not path else [(path, patch)]
            elif path[0] in AS_WRITTEN:
                out.append(ChosenValue(name, written))
                continue
            else:
                pairs = [(path, _get(document, path))]
            pairs = [(p, w) for p, w in pairs if not any(_overlaps(p, u) for u in unused)]
            if not pairs:
                continue
            used = [(p, _project(_get(run.spec, p), w)) for p, w in pairs]
            same = all(_equal(value, w) for (_, value), (_, w) in zip(used, pairs, strict=True))
            notes = [f"{key} ~ {draw}" for key, draw in varied.items() if _inside(key, path)]
            note = f"drawn for each run: {', '.join(notes)}" if notes else None
            if same:
                out.append(ChosenValue(name, written, note=note))
            else:
                text = "; ".join(f"{'.'.join(p)}: {_flow(value)}" for p, value in used)
                out.append(ChosenValue(name, text, written=written, note=note))
    return out


def unused_keys(run: RunFile) -> list[str]:
    """The spec keys an estimate does not use (the recording takes their place)."""
    return [".".join(key) for key in _unused(run)]


def _marked(source: str) -> Iterator[tuple[int, str]]:
    for number, line in enumerate(source.splitlines()):
        if _CHOSEN.search(line) and not line.lstrip().startswith("#"):
            yield number, line.split("#", 1)[0].strip()


def _line_paths(node, path: tuple[str, ...] = (), found: dict | None = None) -> dict:
    """Line number → the path of the outermost key that starts on that line."""
    found = {} if found is None else found
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            child = (*path, str(key.value))
            found.setdefault(key.start_mark.line, child)
            _line_paths(value, child, found)
    return found


def _get(tree, path: tuple[str, ...]):
    for key in path:
        if not isinstance(tree, dict) or key not in tree:
            return None
        tree = tree[key]
    return tree


def _leaves(patch, path: tuple[str, ...]) -> Iterator[tuple[tuple[str, ...], object]]:
    """A variant's patch as (path, written value) at its top-level keys."""
    if isinstance(patch, dict):
        for key, value in patch.items():
            yield (*path, str(key)), value


def _project(used, written):
    """``used`` cut to the keys ``written`` names (its whole self when it lacks one)."""
    if isinstance(used, dict) and isinstance(written, dict):
        if not all(k in used for k in written):
            return used
        return {k: _project(used[k], w) for k, w in written.items()}
    return used


def _equal(a, b) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return float(a) == float(b)
    return a == b


def _flow(value) -> str:
    """A value as one line of YAML flow style."""
    text = yaml.safe_dump([value], default_flow_style=True, width=10**6, sort_keys=False)
    return text.strip()[1:-1]


def _unused(run: RunFile) -> list[tuple[str, ...]]:
    """An estimate's ``unused`` entries ("initial.x, initial.y (the plant's)") as paths."""
    keys = []
    for entry in run.estimate.get("unused", []) if run.is_estimate else []:
        for key in str(entry).split(" (", 1)[0].split(","):
            if key.strip():
                keys.append(tuple(key.strip().split(".")))
    return keys


def _overlaps(path: tuple[str, ...], unused: tuple[str, ...]) -> bool:
    """``path`` is an unused key or lies inside one (``initial`` is used: only some of it
    is not)."""
    return path[: len(unused)] == unused


def _inside(key: str, path: tuple[str, ...]) -> bool:
    parts = tuple(key.split("."))
    return parts[: len(path)] == path
