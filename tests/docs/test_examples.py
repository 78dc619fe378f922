"""Every example shown to a user runs as written: those of ``diffobs --help`` and of each
command's ``--help``, then the shell blocks of README.md and docs/*.md, in that order, in one
folder that holds ``experiments/`` as the repository's root does. Each must exit 0, or 1 with
the checks it failed named (an ablation example shows a claim failing: exit 1 is its result)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from diffobs.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(sys.executable).parent
NOT_RUN = ("make ", "pip ", "cd ", "npm ")  # set-up commands, run by CI itself
HELP_HEADS = ("Examples:", "Start here:")


def help_examples() -> list[tuple[str, str]]:
    """(where, command) of every example under an ``Examples:`` or ``Start here:`` head of
    the group's help and each command's, ``run``'s first (the others read what it writes)."""
    found = []
    commands = sorted(main.list_commands(None), key=lambda name: name != "run")
    for name in ["", *commands]:
        text = CliRunner().invoke(main, [*name.split(), "--help"]).output
        lines = text.splitlines()
        for i, line in enumerate(lines):
            if line.strip() not in HELP_HEADS:
                continue
            for example in lines[i + 1 :]:
                if not example.strip():
                    break
                command = re.split(r"\s{2,}", example.strip())[0]  # before its description
                found.append((f"diffobs {name} --help".replace("  ", " "), command))
    return found


def document_examples() -> list[tuple[str, str]]:
    """(where, command) of every line of the ``sh`` blocks of README.md and docs/*.md."""
    found = []
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = path.read_text("utf-8")
        for block in re.findall(r"```(?:sh|bash|console)\n(.*?)```", text, re.S):
            for line in block.splitlines():
                command = re.sub(r"\s+#.*$", "", line).strip()
                if command and not command.startswith(("#", *NOT_RUN)):
                    found.append((path.name, command))
    return found


def test_the_examples_were_found():
    helps = help_examples()
    documents = document_examples()
    assert any(w == "diffobs --help" for w, _ in helps), helps
    assert any(w == "diffobs run --help" for w, _ in helps), helps
    assert any(w == "README.md" for w, _ in documents), documents
    assert all(c.startswith("diffobs ") for _, c in helps + documents), helps + documents


@pytest.mark.slow
def test_every_example_runs_as_written(tmp_path):
    (tmp_path / "experiments").symlink_to(ROOT / "experiments")
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ['PATH']}"}
    for where, command in help_examples() + document_examples():
        result = subprocess.run(
            ["bash", "-c", command], cwd=tmp_path, env=env, capture_output=True, text=True,
            timeout=600,
        )  # fmt: skip
        said = f"{where}: {command}\n{result.stdout}\n{result.stderr}"
        assert "Traceback" not in result.stderr, said
        assert result.returncode == 0 or (
            result.returncode == 1 and "check failed" in result.stderr
        ), said
