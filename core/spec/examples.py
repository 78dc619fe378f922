"""The specs shipped in ``experiments/`` (installed as ``diffobs.experiments``)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import yaml


def examples_dir() -> Path:
    return Path(str(resources.files("diffobs.experiments")))


def list_examples() -> list[tuple[Path, str]]:
    """(path, description) of every shipped spec, sorted by file name."""
    out = []
    for path in sorted(examples_dir().glob("*.yaml")):
        try:
            data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
        except yaml.YAMLError:
            data = {}
        out.append((path, str(data.get("description", "")) if isinstance(data, dict) else ""))
    return out


def example_path(name: str) -> Path | None:
    """The shipped spec called ``name`` (with or without ``.yaml``), if there is one."""
    for candidate in (name, f"{name}.yaml"):
        path = examples_dir() / candidate
        if path.is_file():
            return path
    return None
