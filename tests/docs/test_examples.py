"""Every example shown to a user runs as written: those of ``diffobs --help`` and of each
command's ``--help``, then the shell blocks of README.md and docs/*.md, in that order, in one
folder that holds ``experiments/`` as the repository's root does. Each must exit with the
code its text implies: 0, unless its comment (after ``#`` in a shell block, after the
command in a help's list) says ``exits 1``, and then 1 with the checks it failed named."""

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


def help_examples() -> list[tuple[str, str, str]]:
    """(where, command, what its text says of it) of every example under an ``Examples:``
    or ``Start here:`` head of the group's help and each command's, ``run``'s first (the
    others read what it writes)."""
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
                if not example.strip().startswith("diffobs ") and found:
                    found[-1] = (*found[-1][:2], f"{found[-1][2]} {example.strip()}")
                    continue  # a line under an example says what it does
                command, _, said = (re.split(r"(\s{2,})", example.strip(), maxsplit=1) + ["", ""])[
                    :3
                ]
                where = f"diffobs {name} --help".replace("  ", " ")
                found.append((where, command, said))
    return found


def document_examples() -> list[tuple[str, str, str]]:
    """(where, command, its comment) of every line of the ``sh`` blocks of README.md and
    docs/*.md."""
    found = []
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = path.read_text("utf-8")
        for block in re.findall(r"```(?:sh|bash|console)\n(.*?)```", text, re.S):
            for line in block.splitlines():
                command, _, comment = line.partition(" #")
                command = command.strip()
                if command and not command.startswith(("#", *NOT_RUN)):
                    found.append((path.name, command, comment))
    return found


def test_the_examples_were_found():
    helps = help_examples()
    documents = document_examples()
    assert any(w == "diffobs --help" for w, _, _ in helps), helps
    assert any(w == "diffobs run --help" for w, _, _ in helps), helps
    assert any(w == "README.md" for w, _, _ in documents), documents
    assert all(c.startswith("diffobs ") for _, c, _ in helps + documents), helps + documents
    assert any("exits 1" in said for _, _, said in helps + documents)  # the README's baseline


@pytest.mark.slow
def test_every_example_runs_as_written(tmp_path):
    (tmp_path / "experiments").symlink_to(ROOT / "experiments")
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ['PATH']}"}
    for where, command, said in help_examples() + document_examples():
        result = subprocess.run(
            ["bash", "-c", command], cwd=tmp_path, env=env, capture_output=True, text=True,
            timeout=600,
        )  # fmt: skip
        shown = f"{where}: {command}  # {said}\n{result.stdout}\n{result.stderr}"
        assert "Traceback" not in result.stderr, shown
        expected = 1 if "exits 1" in said else 0
        assert result.returncode == expected, shown
        if expected == 1:
            assert "check failed" in result.stderr, shown
