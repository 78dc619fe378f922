"""Installed, the code is one package `diffobs`: nothing named core, cli or reports leaks."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

PROBE = """
import importlib.util, sys
leaks = [m for m in ("core", "cli", "reports", "experiments") if importlib.util.find_spec(m)]
found = [m for m in ("diffobs.core", "diffobs.cli", "diffobs.reports", "diffobs.experiments")
         if importlib.util.find_spec(m)]
print(leaks, found)
"""


def test_wheel_installs_only_the_diffobs_package(tmp_path):
    build = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path / "dist"),
            str(REPO),
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    # setuptools' deprecation and configuration warnings (a license table, a data folder
    # taken for a package) are printed at every install: pyproject.toml gives none.
    assert "Warning" not in build.stdout + build.stderr, build.stdout + build.stderr
    (wheel,) = (tmp_path / "dist").glob("diffobs-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert all(n.startswith(("diffobs/", "diffobs-")) for n in names), names
    assert "diffobs/experiments/paper_open_loop.yaml" in names
    assert "diffobs/core/record/foxglove_schemas.json" in names
    assert "diffobs/reports/templates/report.html" in names
    target = tmp_path / "site"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--no-deps",
            "-q",
            "--target",
            str(target),
            str(wheel),
        ],
        check=True,
        capture_output=True,
    )
    # -S: no site-packages (so not the editable install either); cwd outside the repo.
    out = subprocess.run(
        [sys.executable, "-S", "-c", f"import sys; sys.path.insert(0, {str(target)!r})\n{PROBE}"],
        cwd=tmp_path,
        check=True,
        capture_output=True,
        text=True,
    )
    assert out.stdout.strip() == (
        "[] ['diffobs.core', 'diffobs.cli', 'diffobs.reports', 'diffobs.experiments']"
    ), out.stdout + out.stderr


def test_editable_install_exposes_only_diffobs(tmp_path):
    """The environment `make test` built (pip install -e .) maps diffobs.* and nothing else."""
    out = subprocess.run(
        [sys.executable, "-c", PROBE], cwd=tmp_path, check=True, capture_output=True, text=True
    )
    assert out.stdout.strip().startswith("[] "), out.stdout + out.stderr
