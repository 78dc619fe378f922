"""Errors name the mistake: a typo names the key it resembles, every problem of a spec is
listed, a --set error names the --set, extends resolves the shipped names as the CLI does,
and an option without the one it needs is refused."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner
from diffobs.cli.main import main

OPEN_LOOP = Path(__file__).resolve().parents[2] / "experiments" / "paper_open_loop.yaml"


def _invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def _errors(result) -> list[str]:
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    lines = result.stderr.strip().splitlines()
    assert all(line.startswith("Error: ") for line in lines), lines
    return lines


def _line_of(text: str, key: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if line.startswith(key))


def test_every_problem_is_listed_and_a_typo_names_its_key(tmp_path):
    text = OPEN_LOOP.read_text().replace("duration:", "duraton:")
    text = text.replace("seed: 1", "seed: -1\nintegrater: {dt: 1.0e-4}")
    spec = tmp_path / "typo.yaml"
    spec.write_text(text)
    lines = _errors(_invoke("validate", spec))
    assert lines == [
        f"Error: {spec}:{_line_of(text, 'duraton')}: duraton: unknown key; did you mean "
        "duration? (duration is required and missing)",
        f"Error: {spec}:{_line_of(text, 'integrater')}: integrater: unknown key; did you mean "
        "integrator?",
        f"Error: {spec}:{_line_of(text, 'seed')}: seed: must be ≥ 0, got -1",
    ]


def test_a_set_error_names_the_set():
    lines = _errors(_invoke("validate", OPEN_LOOP, "--set", "nosuch.key=1"))
    assert len(lines) == 1 and lines[0].startswith("Error: --set nosuch.key=1: nosuch: "), lines


def test_extends_resolves_a_shipped_name_and_names_the_extending_line(tmp_path):
    spec = tmp_path / "mine.yaml"
    spec.write_text("name: mine\nextends: paper_open_loop.yaml\nduration: 1\n")
    result = _invoke("validate", spec)
    assert result.exit_code == 0 and "ok: mine: 1 s" in result.output, result.output
    spec.write_text("name: mine\nextends: paper_open_lop.yaml\n")
    (line,) = _errors(_invoke("validate", spec))
    assert line.startswith(f"Error: {spec}:2: extends: no such file 'paper_open_lop.yaml'"), line


def test_format_without_figures_dir_is_refused(open_loop_mcap, tmp_path):
    result = _invoke("report", open_loop_mcap, "--format", "png", "-o", tmp_path / "r.html")
    assert result.exit_code == 2 and "--figures-dir" in result.output, result.output
    assert not (tmp_path / "r.html").exists()


def test_a_page_that_cannot_be_a_file_is_one_line_exit_2(open_loop_mcap):
    """/dev/null is a file, so nothing can be made under it: the report says so as a run does
    (the run files' frame writes both), one line, exit 2."""
    (line,) = _errors(_invoke("report", open_loop_mcap, "-o", "/dev/null/x.html"))
    assert line.startswith("Error: /dev/null/x.html: cannot write here: "), line
    (line,) = _errors(_invoke("run", OPEN_LOOP, "--set", "duration=0.1", "-o", "/dev/null/x.mcap"))
    assert line.startswith("Error: /dev/null/x.mcap: cannot write here: "), line


def test_validate_counts_the_channels_info_lists(open_loop_mcap):
    said = _invoke("validate", OPEN_LOOP).output
    listed = _invoke("info", open_loop_mcap).output
    channels = listed.split("  channels\n")[1].split("\n  signal")[0].strip().splitlines()
    assert f"on {len(channels)} channels" in said, (said, channels)
