"""The shape of the code (docs/design.md §Layout): no import cycle anywhere, function-level
imports included; one import direction, cli and api → reports → core (nothing imports the
Python API, api/), and inside core runs → sim →
spec, record → errors, signals (the spec reads the observers' declarations, sim/observers/,
and nothing else of sim); the numba plumbing imports nothing of diffobs; one writer of whole
files; no name defined twice across core; small files."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = {
    "core": "diffobs.core",
    "reports": "diffobs.reports",
    "cli": "diffobs.cli",
    "api": "diffobs",
}
MAX_LINES = 400


def _modules() -> dict[str, Path]:
    """Dotted name → file of every module of the code folders."""
    found = {}
    for folder, package in PACKAGES.items():
        for path in sorted((REPO / folder).rglob("*.py")):
            parts = path.relative_to(REPO / folder).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join((package, *parts))] = path
    return found


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """The diffobs modules that ``name`` imports, at any depth of its code."""
    is_package = path.name == "__init__.py"
    here = name.split(".") if is_package else name.split(".")[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text("utf-8"))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                stem = here[: len(here) - node.level + 1]
                base = ".".join([*stem, base]) if base else ".".join(stem)
            targets = [base] + [f"{base}.{alias.name}" for alias in node.names]
        else:
            continue
        for target in targets:
            while target and target not in MODULES:
                target = target.rpartition(".")[0]
            if target and target != name:
                out.add(target)
    return out


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def test_the_modules_were_found():
    assert "diffobs.core.sim.kernel" in MODULES and "diffobs.cli.main" in MODULES
    assert "diffobs.core.sim.plant" in GRAPH["diffobs.core.sim.kernel"]
    assert "diffobs.core.signals" in GRAPH["diffobs.core.sim.kernel"]


def test_no_import_cycle():
    """Depth-first search for a back edge; the cycle is named if there is one."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(GRAPH[node]):
            if state.get(nxt) == 1:
                cycle = stack[stack.index(nxt) :] + [nxt]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = 2

    for node in sorted(GRAPH):
        if node not in state:
            visit(node)


# (importer prefix, imported prefix) pairs that must not occur: each points back up.
FORBIDDEN = [
    ("diffobs.core", "diffobs.reports"),
    ("diffobs.core", "diffobs.cli"),
    ("diffobs.reports", "diffobs.cli"),
    ("diffobs.core.sim", "diffobs.core.runs"),
    ("diffobs.core.sim", "diffobs.core.estimate"),
    ("diffobs.core.sim", "diffobs.core.cluster"),
    ("diffobs.core.runs", "diffobs.core.cluster"),
    ("diffobs.core.spec", "diffobs.core.cluster"),
    ("diffobs.core.record", "diffobs.core.cluster"),
    ("diffobs.core.runs", "diffobs.core.estimate"),
    ("diffobs.core.record", "diffobs.core.estimate"),
    ("diffobs.core.spec", "diffobs.core.estimate"),
    ("diffobs.core.spec", "diffobs.core.sim"),
    ("diffobs.core.spec", "diffobs.core.runs"),
    ("diffobs.core.spec", "diffobs.core.record"),
    ("diffobs.core.record", "diffobs.core.sim"),
    ("diffobs.core.record", "diffobs.core.runs"),
    ("diffobs.core.estimate", "diffobs.core.identify"),
    ("diffobs.core.sim", "diffobs.core.identify"),
    ("diffobs.core.runs", "diffobs.core.identify"),
    ("diffobs.core.spec", "diffobs.core.identify"),
    ("diffobs.core.record", "diffobs.core.identify"),
    ("diffobs.core.runs", "diffobs.core.orchestrate"),
    ("diffobs.core.cluster", "diffobs.core.orchestrate"),
    ("diffobs.core.signals", "diffobs.core."),
    ("diffobs.core.errors", "diffobs.core."),
]


# The edges a FORBIDDEN pair allows: the spec assembles its observer from the registry.
ALLOWED = {("diffobs.core.spec.model", "diffobs.core.sim.observers")}


@pytest.mark.parametrize("importer, imported", FORBIDDEN)
def test_one_import_direction(importer, imported):
    wrong = [
        (a, b)
        for a, targets in GRAPH.items()
        if a.startswith(importer)
        for b in targets
        if b.startswith(imported) and (a, b) not in ALLOWED
    ]
    assert not wrong, wrong


def test_inside_core_nothing_imports_the_facade():
    """``diffobs.core`` re-exports everything on first use, so a core module importing it
    would reach past the layers above unseen: inside core, modules import each other."""
    wrong = [
        a for a, targets in GRAPH.items()
        if a.startswith("diffobs.core.") and "diffobs.core" in targets
    ]  # fmt: skip
    assert not wrong, wrong


API = {name for name, path in MODULES.items() if path.is_relative_to(REPO / "api")}


def test_nothing_imports_the_python_api():
    """api/ (the package ``diffobs`` itself) is a skin over reports and core, as cli/ is."""
    assert "diffobs" in API and "diffobs._run" in API
    wrong = [(a, b) for a, targets in GRAPH.items() if a not in API for b in targets if b in API]
    assert not wrong, wrong


def test_the_api_reads_through_reports_and_core():
    assert GRAPH["diffobs._load"] >= {"diffobs.reports", "diffobs._run"}
    assert "diffobs.core" in GRAPH["diffobs._simulate"]
    assert not any(b.startswith("diffobs.cli") for a in API for b in GRAPH[a])


def test_the_jit_plumbing_imports_no_domain_module():
    assert GRAPH["diffobs.core.sim.numba_jit"] == set()


def test_no_process_wide_import_hooks():
    """Nothing of diffobs edits ``sys.meta_path`` or ``sys.path_hooks``."""
    for name, path in MODULES.items():
        text = path.read_text("utf-8")
        assert "meta_path" not in text and "path_hooks" not in text, name


def test_one_writer_of_whole_files():
    """Every file diffobs writes whole goes through the run files' frame
    (core/runs/frame.py): no other module renames a file into place or names a ``.part``."""
    for name, path in MODULES.items():
        if name == "diffobs.core.runs.frame":
            continue
        tree = ast.parse(path.read_text("utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and node.attr in ("replace", "rename"):
                owner = node.value
                assert not (isinstance(owner, ast.Name) and owner.id == "os"), (name, node.lineno)
            if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):  # name + ".part"
                right = node.right
                made = isinstance(right, ast.Constant) and str(right.value).endswith(".part")
                assert not made, (name, node.lineno)


OBSERVER_MODULES = "diffobs.core.sim.observers."


def _public_definitions(path: Path) -> set[str]:
    """The public classes and functions ``path`` defines at its top level."""
    tree = ast.parse(path.read_text("utf-8"))
    kinds = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)
    return {n.name for n in tree.body if isinstance(n, kinds) and not n.name.startswith("_")}


def test_no_name_defined_twice_across_core():
    """One name, one thing: no public class or function is defined by two modules of core,
    except the observer contract's stages (``rates``, ``measure``, …), which every module
    of sim/observers/ defines for itself (§Observers)."""
    where: dict[str, list[str]] = {}
    for name, path in MODULES.items():
        if name.startswith("diffobs.core."):
            for defined in _public_definitions(path):
                where.setdefault(defined, []).append(name)
    twice = {
        defined: modules
        for defined, modules in where.items()
        if len(modules) > 1 and not all(m.startswith(OBSERVER_MODULES) for m in modules)
    }
    assert not twice, twice


@pytest.mark.parametrize("name", sorted(MODULES))
def test_small_files(name):
    lines = len(MODULES[name].read_text("utf-8").splitlines())
    assert lines <= MAX_LINES, f"{MODULES[name].relative_to(REPO)}: {lines} lines"


def test_every_relative_import_resolves():
    """Every relative import names a module of the tree (a typo would hide an edge)."""
    for name, path in MODULES.items():
        here = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
        for node in ast.walk(ast.parse(path.read_text("utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.level and node.module:
                stem = here[: len(here) - node.level + 1]
                target = ".".join([*stem, node.module])
                assert target in MODULES, (name, target)


def test_reports_and_cli_use_the_one_public_surface():
    """Outside core, code imports ``diffobs.core`` itself, never one of its modules."""
    inside = [
        (name, target)
        for name, targets in GRAPH.items()
        if not name.startswith("diffobs.core")
        for target in targets
        if target.startswith("diffobs.core.")
    ]
    assert not inside, inside


def test_no_module_imports_another_packages_private_name():
    """A name with a leading underscore is its module's own: no other module imports it; a
    module with one is its package's own: no other package (folder) imports it."""
    wrong = []
    for name, path in MODULES.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text("utf-8"))):
            if not isinstance(node, ast.ImportFrom) or not (node.level or node.module):
                continue
            here = package.split(".")
            base = node.module or ""
            if node.level:
                stem = here[: len(here) - node.level + 1]
                base = ".".join([*stem, base]) if base else ".".join(stem)
            private = [a.name for a in node.names if _private(a.name)]
            last = base.split(".")[-1]
            owner = base.rpartition(".")[0] if _private(last) else base
            if private or _private(last) and owner != package:
                wrong.append(f"{path.relative_to(REPO)}:{node.lineno}: {base} {private}")
    assert not wrong, "\n".join(wrong)


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")
