"""docs/python.md's example session runs as written: its ``sh`` and ``pycon`` blocks in
order, in one empty folder, each ``pycon`` block a doctest whose printed values must be the
ones shown (one namespace across the blocks, as in one notebook)."""

from __future__ import annotations

import doctest
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "python.md"
BIN = Path(sys.executable).parent
BLOCK = re.compile(r"^```(sh|pycon)\n(.*?)^```", re.M | re.S)
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def blocks() -> list[tuple[str, str, int]]:
    """(kind, text, line of its first line) of each ``sh`` and ``pycon`` block, in order."""
    text = PAGE.read_text(encoding="utf-8")
    return [
        (m.group(1), m.group(2), text.count("\n", 0, m.start(2)) + 1) for m in BLOCK.finditer(text)
    ]


def _run_shell(text: str, line: int, folder: Path) -> None:
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ['PATH']}"}
    for command in text.splitlines():
        command = re.sub(r"\s+#.*$", "", command).strip()
        if not command or command.startswith("pip "):  # set-up, done by the environment
            continue
        result = subprocess.run(
            ["bash", "-c", command], cwd=folder, env=env, capture_output=True, text=True
        )
        said = f"docs/python.md:{line}: {command}\n{result.stdout}{result.stderr}"
        assert result.returncode == 0, said


def test_the_page_has_a_session():
    kinds = [kind for kind, _, _ in blocks()]
    assert kinds.count("pycon") >= 5 and "sh" in kinds, kinds


@pytest.mark.slow
def test_the_example_session_runs_as_written(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    parser = doctest.DocTestParser()
    for kind, text, line in blocks():
        if kind == "sh":
            _run_shell(text, line, tmp_path)
            continue
        test = parser.get_doctest(text, namespace, f"python.md:{line}", str(PAGE), line - 1)
        report: list[str] = []
        runner = doctest.DocTestRunner(optionflags=FLAGS)
        result = runner.run(test, out=report.append, clear_globs=False)
        assert result.failed == 0, "".join(report)
        namespace.update(test.globs)
