"""Every name benchmarks/ imports from diffobs exists, function-level imports included: a
bench row that runs only under ``make bench`` cannot lose a renamed name unseen."""

from __future__ import annotations

import ast
import importlib
import importlib.util
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
IMPORTS = sorted(
    (path.relative_to(BENCHMARKS).as_posix(), node.module, alias.name)
    for path in BENCHMARKS.rglob("*.py")
    for node in ast.walk(ast.parse(path.read_text("utf-8")))
    if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("diffobs")
    for alias in node.names
)


def test_the_imports_were_found():
    assert ("cluster.py", "diffobs.core.cluster.connect", "ClusterTarget") in IMPORTS


@pytest.mark.parametrize("file, module, name", IMPORTS)
def test_each_imported_name_exists(file, module, name):
    imported = importlib.import_module(module)
    submodule = hasattr(imported, "__path__") and importlib.util.find_spec(f"{module}.{name}")
    assert hasattr(imported, name) or submodule, f"benchmarks/{file}: {module} has no {name}"
