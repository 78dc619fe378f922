"""Every code name and path that docs/, the README and the docstrings and comments of the
code and its tests cite exists: a file path (``core/sim/kernel.py``), a name in a file
(``core/sim/kernel.py: stage_at``), a dotted name of the package (``signals.CHANNELS``), and
the targets of the docstrings' roles (:func:`~.scan.scan`, resolved as Sphinx would, from
the module that cites them)."""

from __future__ import annotations

import builtins
import importlib
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PACKAGES = {
    "core": "diffobs.core",
    "reports": "diffobs.reports",
    "cli": "diffobs.cli",
    "api": "diffobs",
}
CODE = [
    p
    for folder in (*PACKAGES, "benchmarks", "tests")
    for p in sorted((REPO / folder).rglob("*.py"))
    if "node_modules" not in p.parts
]
PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
TOP = ("api", "core", "cli", "reports", "tests", "benchmarks", "docs", "experiments", ".ci")

_TOPS = "|".join(re.escape(t) for t in TOP)
PATH = re.compile(rf"(?<![\w./-])((?:{_TOPS})/[\w./-]*\w)")
NAME_IN_FILE = re.compile(r"`((?:api|core|cli|reports|tests|benchmarks)/[\w/]+\.py): (\w+)`")
DOTTED = re.compile(r"`((?:signals|errors|spec|sim|runs|record|estimate|cluster)\.[\w.]+)`")
ROLE = re.compile(r":(?:func|class|mod|data|meth|attr):`~?([^`]+)`")


def _module_name(path: Path) -> str | None:
    parts = path.relative_to(REPO).with_suffix("").parts
    if parts[0] not in PACKAGES:
        return None
    parts = parts[:-1] if parts[-1] == "__init__" else parts
    return ".".join((PACKAGES[parts[0]], *parts[1:]))


def _resolve(dotted: str) -> bool:
    """``a.b.c`` names a module, or an attribute chain of one."""
    parts = dotted.split(".")
    for n in range(len(parts), 0, -1):
        try:
            value = importlib.import_module(".".join(parts[:n]))
        except ImportError:
            continue
        for part in parts[n:]:
            if not hasattr(value, part):
                return False
            value = getattr(value, part)
        return True
    return False


def _resolve_module(name: str) -> bool:
    try:
        importlib.import_module(name)
    except ImportError:
        return False
    return True


def _names_code(dotted: str) -> bool:
    """``signals.CHANNELS`` (a module's name) or ``spec.load.check_timing`` (a module of a
    package's) cite code; ``spec.observer.kind`` is a spec's field, not a module's name."""
    first, _, rest = dotted.partition(".")
    package = importlib.import_module(f"diffobs.core.{first}")
    if not hasattr(package, "__path__"):
        return True
    return _resolve_module(f"diffobs.core.{first}.{rest.split('.')[0]}")


def _a_class_has(module: str, name: str) -> bool:
    """A bare :meth: in a class's docstring names the class's own attribute."""
    values = vars(importlib.import_module(module)).values()
    return any(isinstance(v, type) and hasattr(v, name) for v in values)


def _role_target(target: str, module: str, is_package: bool) -> str:
    """The absolute dotted name of a role's target in ``module`` (Sphinx's rules: leading
    dots climb from the module's package, a bare name is the module's own)."""
    if target.startswith("."):
        dots = len(target) - len(target.lstrip("."))
        here = module.split(".") if is_package else module.split(".")[:-1]
        return ".".join([*here[: len(here) - dots + 1], target.lstrip(".")])
    if target.startswith("diffobs."):
        return target
    return f"{module}.{target}"


def _defined(path: Path, name: str) -> bool:
    text = path.read_text(encoding="utf-8")
    return re.search(rf"^\s*(def|class)\s+{name}\b|^\s*{name}\s*[:=]", text, re.M) is not None


def _cited_paths(text: str) -> set[str]:
    found = set()
    for match in PATH.finditer(text):
        cited = match.group(1).rstrip(".")
        if "*" in cited or "<" in cited or cited.endswith("/"):
            continue
        found.add(cited)
    return found


@pytest.mark.parametrize("path", PAGES + CODE, ids=lambda p: str(p.relative_to(REPO)))
def test_cited_paths_and_names_exist(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    missing = []
    for cited in _cited_paths(text):
        target = REPO / cited
        if not target.exists() and not (path.parent / cited).exists():
            missing.append(cited)
    for file, name in NAME_IN_FILE.findall(text):
        if not (REPO / file).exists() or not _defined(REPO / file, name):
            missing.append(f"{file}: {name}")
    for dotted in DOTTED.findall(text):
        if _names_code(dotted) and not _resolve(f"diffobs.core.{dotted}"):
            missing.append(dotted)
    module = _module_name(path)
    if module is not None:
        for target in ROLE.findall(text):
            target = target.split("(")[0]
            if target in dir(builtins) or target.split(".")[0] in ("numpy", "np", "numba"):
                continue
            if not _resolve(_role_target(target, module, path.name == "__init__.py")) and not (
                "." not in target and _a_class_has(module, target)
            ):
                missing.append(f":{target}:")
    assert not missing, f"{path.relative_to(REPO)} cites what does not exist: {sorted(missing)}"
