"""Installed, the code is one package `diffobs`: nothing named core, cli or reports leaks, and
a `diffobs/` folder in the current directory (a clone) does not shadow it."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

PROBE = """
import importlib.util, sys
leaks = [m for m in ("core", "cli", "reports", "experiments") if importlib.util.find_spec(m)]
found = [m for m in ("diffobs.core", "diffobs.cli", "diffobs.reports", "diffobs.experiments")
         if importlib.util.find_spec(m)]
print(leaks, found)
"""


def _pip(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pip", *args], check=True, capture_output=True, text=True
    )


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel ``pip wheel .`` builds from the working tree."""
    dist = tmp_path_factory.mktemp("dist")
    # From a copy without build/ (setuptools would take a stale build/lib as it found it),
    # environments or outputs: the wheel a fresh clone builds.
    tree = tmp_path_factory.mktemp("tree") / "diffobs"

    def skip(folder: str, names: list[str]) -> list[str]:
        top = Path(folder) == REPO
        return [
            n
            for n in names
            if n in ("node_modules", "__pycache__")
            or n.endswith(".egg-info")
            or (top and (n.startswith((".git", ".venv")) or n in ("build", "runs")))
        ]

    shutil.copytree(REPO, tree, ignore=skip, symlinks=True)
    build = _pip("wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(dist), str(tree))
    # setuptools' deprecation and configuration warnings (a license table, a data folder
    # taken for a package) are printed at every install: pyproject.toml gives none.
    assert "Warning" not in build.stdout + build.stderr, build.stdout + build.stderr
    (built,) = dist.glob("diffobs-*.whl")
    return built


@pytest.fixture(scope="module")
def site(wheel, tmp_path_factory) -> Path:
    """A folder the wheel is installed into, as pip installs it into site-packages."""
    target = tmp_path_factory.mktemp("site")
    _pip("install", "--no-deps", "-q", "--target", str(target), str(wheel))
    return target


def test_wheel_installs_only_the_diffobs_package(wheel, site, tmp_path):
    names = zipfile.ZipFile(wheel).namelist()
    assert all(n.startswith(("diffobs/", "diffobs-")) for n in names), names
    assert "diffobs/__init__.py" in names  # api/: diffobs is a regular package
    assert "diffobs/experiments/paper_open_loop.yaml" in names
    assert "diffobs/core/record/foxglove_schemas.json" in names
    assert "diffobs/reports/templates/report.html" in names
    assert "diffobs/reports/foxglove/foxglove_layout.json" in names
    # -S: no site-packages (so not the editable install either); cwd outside the repo.
    out = subprocess.run(
        [sys.executable, "-S", "-c", f"import sys; sys.path.insert(0, {str(site)!r})\n{PROBE}"],
        cwd=tmp_path,
        check=True,
        capture_output=True,
        text=True,
    )
    assert out.stdout.strip() == (
        "[] ['diffobs.core', 'diffobs.cli', 'diffobs.reports', 'diffobs.experiments']"
    ), out.stdout + out.stderr


def test_the_wheel_holds_every_module_of_the_tree(wheel):
    """Every .py of the folders installed as diffobs is in the wheel: a new subpackage that
    pyproject.toml's ``packages`` does not list would be missing from every `pip install .`
    (the editable install the tests run in finds it anyway)."""
    names = set(zipfile.ZipFile(wheel).namelist())
    folders = {"api": "diffobs", "core": "diffobs/core", "cli": "diffobs/cli",
               "reports": "diffobs/reports", "experiments": "diffobs/experiments"}  # fmt: skip
    missing = [
        f"{target}/{path.relative_to(REPO / folder)}"
        for folder, target in folders.items()
        for path in sorted((REPO / folder).rglob("*.py"))
        if "__pycache__" not in path.parts
        and f"{target}/{path.relative_to(REPO / folder).as_posix()}" not in names
    ]
    assert not missing, missing


def test_editable_install_exposes_only_diffobs(tmp_path):
    """The environment `make test` built (pip install -e .) maps diffobs.* and nothing else."""
    out = subprocess.run(
        [sys.executable, "-c", PROBE], cwd=tmp_path, check=True, capture_output=True, text=True
    )
    assert out.stdout.strip().startswith("[] "), out.stdout + out.stderr


WHICH = "import diffobs, diffobs.core; print(diffobs.__file__, diffobs.core.__file__, diffobs.load)"


def _a_clone(folder: Path, kind: str) -> None:
    """``folder/diffobs``: a copy of the repository's layout whose core is not the installed
    one, or a symlink to the repository itself (both have no ``__init__.py`` at the top)."""
    if kind == "symlink":
        (folder / "diffobs").symlink_to(REPO, target_is_directory=True)
        return
    for package in ("core", "cli", "reports"):
        (folder / "diffobs" / package).mkdir(parents=True)
        (folder / "diffobs" / package / "__init__.py").write_text(
            "raise SystemExit('imported the clone')\n"
        )


def _start_python_in(folder: Path, site: Path) -> subprocess.CompletedProcess:
    """The venv's Python started in ``folder`` (which ``-c`` puts first on sys.path, as a
    REPL or a notebook kernel does), with ``site`` installed."""
    env = {**os.environ, "PYTHONPATH": str(site)}
    return subprocess.run(
        [sys.executable, "-c", WHICH], cwd=folder, env=env, capture_output=True, text=True
    )


@pytest.mark.parametrize("kind", ["copy", "symlink"])
def test_the_installed_package_wins_over_a_diffobs_folder_here(site, tmp_path, kind):
    """The import system takes the first regular package on sys.path, but only notes a
    folder without ``__init__.py`` as one portion of a namespace package and goes on: the
    installed ``diffobs/__init__.py`` (api/) wins over the clone in the current folder."""
    _a_clone(tmp_path, kind)
    out = _start_python_in(tmp_path, site)
    assert out.returncode == 0, out.stdout + out.stderr
    init, core, load = out.stdout.split(maxsplit=2)
    assert init == str(site / "diffobs" / "__init__.py"), out.stdout
    assert core == str(site / "diffobs" / "core" / "__init__.py"), out.stdout
    assert load.startswith("<function load"), out.stdout


def test_a_namespace_diffobs_would_be_merged_with_the_clone(site, tmp_path):
    """The mechanism the test above relies on: without ``diffobs/__init__.py`` the installed
    package is a namespace portion too, merged after the current folder's, whose core wins."""
    namespace = tmp_path / "namespace-site"
    shutil.copytree(site, namespace)
    (namespace / "diffobs" / "__init__.py").unlink()
    here = tmp_path / "here"
    here.mkdir()
    _a_clone(here, "copy")
    out = _start_python_in(here, namespace)
    assert out.returncode != 0 and "imported the clone" in out.stderr, out.stdout + out.stderr


def test_above_a_clone_the_editable_install_is_imported(tmp_path):
    """Started above a clone named ``diffobs`` (here a symlink to this repository), the
    environment `make` built imports its own api/, not the clone as a namespace package:
    the clone's root ``__init__.py`` hands the import on to the installed diffobs."""
    _a_clone(tmp_path, "symlink")
    out = subprocess.run(
        [sys.executable, "-c", WHICH], cwd=tmp_path, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stdout + out.stderr
    init, core, load = out.stdout.split(maxsplit=2)
    assert init == str(REPO / "api" / "__init__.py"), out.stdout
    assert core == str(REPO / "core" / "__init__.py"), out.stdout
    assert load.startswith("<function load"), out.stdout


def test_above_a_clone_without_an_install_the_error_names_the_folder(tmp_path):
    """With no diffobs installed (-S: no site-packages, so no editable hook), the import
    fails with one ImportError naming the clone's folder and how to install it."""
    _a_clone(tmp_path, "symlink")
    out = subprocess.run(
        [sys.executable, "-S", "-c", "import diffobs"], cwd=tmp_path, capture_output=True, text=True
    )
    assert out.returncode == 1
    last = out.stderr.strip().splitlines()[-1]
    assert last.startswith("ImportError: `import diffobs` found " + str(tmp_path / "diffobs")), last
    assert f"pip install -e {tmp_path / 'diffobs'}" in last, last
