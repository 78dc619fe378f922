"""The command line (cli/), run through click's CliRunner and the installed script.

Exit codes: 0 success, 2 bad input with one ``Error: `` line and never a traceback.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner, Result
from diffobs.cli.main import main

COMMANDS = ("run", "report", "validate", "info", "examples", "schema")
# docs/mcap.md: the scalar contract channels; /regulation/error only for runs with a target.
OPEN_LOOP_TOPICS = (
    "/robot/state",
    "/robot/measurement",
    "/observer/estimate",
    "/observer/error",
    "/control",
)
DURATION, LOG_RATE_HZ = 1, 1000  # the shipped specs log at 1 kHz; runs here last 1 s
TICKS = DURATION * LOG_RATE_HZ + 1


def invoke(*args: str | Path) -> Result:
    return CliRunner().invoke(main, [str(a) for a in args])


def shown(result: Result) -> str:
    """Everything a failing assertion should show about a run of the CLI."""
    return (
        f"exit {result.exit_code}, exception {result.exception!r}\n"
        f"--- stdout\n{result.stdout}--- stderr\n{result.stderr}"
    )


def assert_bad_input(result: Result, *fragments: str) -> None:
    """Exit 2, one ``Error: `` line on stderr holding every fragment, no traceback."""
    assert result.exit_code == 2, shown(result)
    assert isinstance(result.exception, SystemExit), shown(result)  # not a crash
    assert "Traceback" not in result.output, shown(result)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), shown(result)
    for fragment in fragments:
        assert fragment in lines[0], f"{fragment!r} missing\n{shown(result)}"


def line_of(text: str, start: str) -> int:
    """1-based number of the one line of ``text`` that starts with ``start``."""
    found = [i for i, line in enumerate(text.splitlines(), 1) if line.startswith(start)]
    assert len(found) == 1, f"{start!r} on lines {found}"
    return found[0]


def channel_counts(info_text: str) -> dict[str, int]:
    """``{topic: count}`` from the ``/topic   N messages`` lines of ``diffobs info``."""
    counts = {}
    for line in info_text.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[0].startswith("/") and parts[2] == "messages":
            counts[parts[0]] = int(parts[1])
    return counts


def diffobs_script() -> Path:
    """The installed ``diffobs`` console script (beside this Python, else on PATH)."""
    beside = Path(sys.executable).parent / "diffobs"
    if beside.is_file():
        return beside
    found = shutil.which("diffobs")
    if not found:
        pytest.skip("the diffobs console script is not installed")
    return Path(found)


@pytest.fixture(scope="module")
def open_loop_run(tmp_path_factory) -> tuple[Result, Path]:
    """One 1 s noise-free run of the shipped open-loop spec, shared by the tests below."""
    from diffobs.core import example_path

    out = tmp_path_factory.mktemp("run") / "x.mcap"
    spec = example_path("paper_open_loop.yaml")
    result = invoke(
        "run",
        spec,
        "--set",
        f"duration={DURATION}",
        "--set",
        "noise.std=0",
        "--set",
        "checks=[]",
        "-o",
        out,
    )  # 1 s runs: the shipped checks look at later times
    return result, out


# --- validate, run, info


@pytest.mark.parametrize(
    ("fixture", "name"),
    [("paper_open_loop_path", "paper-open-loop"), ("paper_closed_loop_path", "paper-closed-loop")],
)
def test_validate_shipped_spec(fixture: str, name: str, request) -> None:
    result = invoke("validate", request.getfixturevalue(fixture))
    assert result.exit_code == 0, shown(result)
    assert result.stdout.startswith(f"ok: {name}"), shown(result)


def test_validate_finds_a_shipped_spec_by_name(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # no such file here: the shipped one is used
    result = invoke("validate", "paper_open_loop.yaml")
    assert result.exit_code == 0 and "ok: paper-open-loop" in result.stdout, shown(result)


def test_run_writes_the_mcap(open_loop_run) -> None:
    result, out = open_loop_run
    assert result.exit_code == 0, shown(result)
    assert out.is_file(), shown(result)
    assert not out.with_name(out.name + ".part").exists(), shown(result)
    assert "final |v̄|" in result.stdout and str(out) in result.stdout, shown(result)
    assert result.stdout.startswith(f"ok: t = {DURATION} s"), shown(result)


def test_info_lists_channels_and_counts(open_loop_run) -> None:
    _, out = open_loop_run
    result = invoke("info", out)
    assert result.exit_code == 0, shown(result)
    counts = channel_counts(result.stdout)
    for topic in OPEN_LOOP_TOPICS:
        assert counts.get(topic) == TICKS, f"{topic}: want {TICKS} messages\n{shown(result)}"
    assert "/regulation/error" not in counts, shown(result)
    assert "paper-open-loop" in result.stdout and "noise.std=0" in result.stdout, shown(result)


def test_closed_loop_run_has_the_regulation_channel(tmp_path: Path, paper_closed_loop_path) -> None:
    out = tmp_path / "closed.mcap"
    result = invoke(
        "run",
        paper_closed_loop_path,
        "--set",
        f"duration={DURATION}",
        "--set",
        "checks=[]",
        "-o",
        out,
    )
    assert result.exit_code == 0 and out.is_file(), shown(result)
    result = invoke("info", out)
    assert result.exit_code == 0, shown(result)
    counts = channel_counts(result.stdout)
    for topic in (*OPEN_LOOP_TOPICS, "/regulation/error"):
        assert counts.get(topic) == TICKS, f"{topic}: want {TICKS} messages\n{shown(result)}"


# --- bad input: exit 2, one line, no traceback, no file


def _broken(tmp_path: Path, spec: Path, old: str, new: str) -> tuple[Path, int]:
    """A copy of ``spec`` with the line starting ``old`` replaced by ``new``; (path, line)."""
    text = spec.read_text(encoding="utf-8")
    line = line_of(text, old)
    lines = text.splitlines()
    lines[line - 1] = new
    path = tmp_path / "broken.yaml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path, line


BROKEN = {
    "unknown-key": ("description:", "descripton: typo", "descripton", "did you mean description?"),
    "wrong-type": ("  a3: 9", "  a3: nine", "observer.a3", "expected a number"),
    "log-rate-misfits-dt": ("log:", "log: {rate_hz: 3000}", "log.rate_hz", "does not fit"),
    "malformed-yaml": ("  a3: 9", "  a3: 9: 9", "", "not valid YAML"),
    "unknown-kind": ("noise:", "noise: {kind: pink}", "noise", "accepted: 'gaussian'"),
}


@pytest.mark.parametrize("command", ["run", "validate"])
@pytest.mark.parametrize(("old", "new", "key", "says"), BROKEN.values(), ids=BROKEN.keys())
def test_bad_spec_exits_2(command, old, new, key, says, tmp_path, paper_open_loop_path) -> None:
    spec, line = _broken(tmp_path, paper_open_loop_path, old, new)
    out = tmp_path / "x.mcap"
    extra = ["-o", out] if command == "run" else []
    result = invoke(command, spec, *extra)
    assert_bad_input(result, f"{spec}:{line}: {key}", says)
    assert not out.exists() and not out.with_name("x.mcap.part").exists(), shown(result)


def test_bad_set_exits_2(tmp_path: Path, paper_open_loop_path: Path) -> None:
    out = tmp_path / "x.mcap"
    result = invoke("run", paper_open_loop_path, "--set", "observer.bogus=1", "-o", out)
    assert_bad_input(result, "--set observer.bogus=1", "observer.bogus", "accepted here:")
    assert not out.exists() and not out.with_name("x.mcap.part").exists(), shown(result)
    result = invoke("run", paper_open_loop_path, "--set", "noise.std", "-o", out)
    assert_bad_input(result, "--set noise.std", "KEY=VALUE")
    assert not out.exists(), shown(result)


def test_missing_spec_file_exits_2(tmp_path: Path) -> None:
    missing, out = tmp_path / "nowhere.yaml", tmp_path / "x.mcap"
    result = invoke("run", missing, "-o", out)
    assert_bad_input(result, str(missing), "no such file")
    assert not out.exists() and not out.with_name("x.mcap.part").exists(), shown(result)


READERS = pytest.mark.parametrize("command", ["info", "report"])


@READERS
def test_reader_on_a_missing_file_exits_2(tmp_path: Path, command: str) -> None:
    missing = tmp_path / "nowhere.mcap"
    assert_bad_input(invoke(command, missing), str(missing), "no such file")


@READERS
def test_reader_on_a_non_mcap_file_exits_2(tmp_path: Path, command: str) -> None:
    path = tmp_path / "notes.mcap"
    path.write_text("not an mcap file\n", encoding="utf-8")
    assert_bad_input(invoke(command, path), str(path), "not an MCAP file")
    assert not list(tmp_path.glob("*.html*"))


def _foreign(path: Path) -> Path:
    from mcap.writer import Writer

    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="", library="someone-else")
        schema_id = writer.register_schema(
            name="s", encoding="jsonschema", data=b'{"type":"object"}'
        )
        channel_id = writer.register_channel(
            topic="/x", message_encoding="json", schema_id=schema_id
        )
        writer.add_message(channel_id, log_time=0, data=b'{"a": 1}', publish_time=0)
        writer.add_message(channel_id, log_time=2_000_000_000, data=b'{"a": 2}', publish_time=0)
        writer.finish()
    return path


def test_report_on_a_foreign_mcap_exits_2(tmp_path: Path) -> None:
    path = _foreign(tmp_path / "foreign.mcap")
    assert_bad_input(invoke("report", path), str(path), "not a diffobs run")
    assert not list(tmp_path.glob("*.html*"))


def test_info_describes_a_foreign_mcap_as_a_recording(tmp_path: Path) -> None:
    """What the file holds, as `ros2 bag info` and `mcap info` tell it, and why `estimate`
    would need topic flags for it."""
    path = _foreign(tmp_path / "foreign.mcap")
    result = invoke("info", path)
    assert result.exit_code == 0, result.output
    out = result.stdout
    assert "written by  someone-else (profile none)" in out, out
    assert "duration    2 s" in out and "messages    2" in out, out
    assert "    /x  s          2 msgs        1 Hz  [json]" in out, out
    assert "pose         none: no topic of a type that gives the pose" in out, out


def test_report_writes_html_beside_the_run(open_loop_run) -> None:
    _, mcap = open_loop_run
    result = invoke("report", mcap)
    assert result.exit_code == 0, shown(result)
    page = mcap.with_suffix(".html")
    assert page.is_file() and f"report: {page}" in result.stdout, shown(result)
    assert not page.with_name(page.name + ".part").exists()
    assert "Fig. 2. Transient behavior of v̄ and ω̄" in page.read_text(encoding="utf-8")


# --- examples, schema, help


def test_examples_lists_the_paper_specs() -> None:
    result = invoke("examples")
    assert result.exit_code == 0, shown(result)
    assert "paper_open_loop.yaml" in result.stdout, shown(result)
    assert "paper_closed_loop.yaml" in result.stdout, shown(result)


def test_schema_is_json() -> None:
    result = invoke("schema")
    assert result.exit_code == 0, shown(result)
    schema = json.loads(result.stdout)
    assert schema["title"] == "diffobs experiment spec", shown(result)
    whole, patch = schema["else"], schema["then"]  # a spec, and a file that extends one
    assert schema["type"] == "object" and "observer" in whole["properties"], shown(result)
    assert "duration" in whole["required"] and "required" not in patch, shown(result)


def test_help_lists_the_commands() -> None:
    result = invoke("--help")
    assert result.exit_code == 0, shown(result)
    for command in COMMANDS:
        assert f"\n  {command} " in result.stdout, f"{command!r} not listed\n{shown(result)}"


def test_installed_script_help() -> None:
    proc = subprocess.run(
        [str(diffobs_script()), "--help"], capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 0, proc.stderr
    for command in COMMANDS:
        assert f"\n  {command} " in proc.stdout, proc.stdout


def test_installed_script_bad_spec_has_no_traceback(tmp_path: Path) -> None:
    spec = tmp_path / "bad.yaml"
    spec.write_text("name: Bad_Name\n", encoding="utf-8")
    proc = subprocess.run(
        [str(diffobs_script()), "validate", str(spec)], capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr, proc.stderr
    assert proc.stderr.startswith(f"Error: {spec}:1: "), proc.stderr
    lines = proc.stderr.strip().splitlines()  # every problem, the missing keys in one line
    assert len(lines) == 2 and all(line.startswith(f"Error: {spec}:1: ") for line in lines)
    assert "name: 'Bad_Name' must match" in lines[0], lines
    assert lines[1].endswith(
        "required keys are missing: duration, seed, integrator, log, "
        "robot, friction, observer, controller, noise, initial"
    ), lines


def test_the_executable_flushes_what_was_printed_before_it_exits() -> None:
    """The executable leaves by os._exit (cli/main.py: entry), which drops what a buffered
    stream still holds: entry flushes stdout first. (click.echo flushes each write; a plain
    print to a pipe waits in its buffer, as the stand-in command's here does, unless
    PYTHONUNBUFFERED is set: it is not, here.)"""
    code = (
        "import sys\n"
        "import diffobs.cli.main as cli\n"
        "def command():\n"
        "    print('x' * 3000, end='')\n"
        "    sys.exit(3)\n"
        "cli.main = command\n"
        "cli.entry()\n"
    )
    buffered = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, env=buffered
    )
    assert proc.returncode == 3, proc.stderr
    assert proc.stdout == "x" * 3000, proc.stdout[-200:]


def test_installed_script_keeps_a_failed_runs_exit_code(tmp_path: Path) -> None:
    """Runs whose check fails exit 1 through os._exit, their files and index written whole."""
    from diffobs.core import example_path

    proc = subprocess.run(
        [str(diffobs_script()), "run", str(example_path("paper_noise_free.yaml")), "-q",
         "--set", "observer.a1=0.5", "--set", "duration=2", "--out-dir", str(tmp_path)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 1, (proc.stdout, proc.stderr)
    assert "check failed" in proc.stderr, proc.stderr
    written = sorted(p.name for p in tmp_path.rglob("*") if p.is_file())
    assert "index.json" in written and any(name.endswith(".mcap") for name in written), written
    assert not [name for name in written if name.endswith(".part")], written


@pytest.mark.parametrize(
    ("code", "status"), [(None, 0), (0, 0), (2, 2), (130, 130), (256, 0), (-1, 255), ("x", 1)]
)
def test_exit_codes_are_those_of_sys_exit(code, status, capsys) -> None:
    from diffobs.cli.main import _exit_code

    assert _exit_code(code) == status
    assert capsys.readouterr().err == ("x\n" if code == "x" else "")


HEAVY = ("numpy", "pydantic", "numba", "scipy", "matplotlib")


def test_help_imports_no_heavy_library() -> None:
    code = (
        "import sys\n"
        "from diffobs.cli.main import main\n"
        "try:\n"
        "    main(['--help'])\n"
        "except SystemExit:\n"
        "    pass\n"
        f"print('HEAVY', sorted(m for m in {HEAVY!r} if m in sys.modules))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "HEAVY []" in proc.stdout, proc.stdout[-500:]


def test_installed_script_help_imports_no_heavy_library() -> None:
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", str(diffobs_script()), "--help"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    imported = {
        line.rsplit("|", 1)[-1].strip().split(".")[0]
        for line in proc.stderr.splitlines()
        if line.startswith("import time:") and "|" in line
    }
    assert "click" in imported, "importtime output not understood:\n" + proc.stderr[-2000:]
    heavy = sorted(set(HEAVY) & imported)
    assert not heavy, f"diffobs --help imports {heavy}"


def test_ctrl_c_outside_a_run_exits_130_with_one_line(monkeypatch, tmp_path):
    """A report stopped by Ctrl-C says so in one line and exits 130, as a run does."""
    from diffobs.reports.compare import page_runs

    def interrupted(paths):
        raise KeyboardInterrupt

    monkeypatch.setattr(page_runs, "open_for_page", interrupted)
    result = invoke("report", tmp_path / "any.mcap", "-o", tmp_path / "page.html")
    assert result.exit_code == 130, shown(result)
    assert "interrupted" in result.output and "Traceback" not in result.output
    assert not list(tmp_path.iterdir())


def test_several_runs_off_a_terminal_print_their_failures_and_a_summary(tmp_path, experiments):
    """Not on a terminal, an experiment prints one line per failed run (none for the runs that
    pass), a progress line at each tenth of its runs, and the summary line; a sweep of six
    runs with one bad point prints one failure and six progress lines."""
    spec = tmp_path / "sweep.yaml"
    spec.write_text(
        f"extends: {experiments / 'paper_noise_free.yaml'}\nname: sweep\n"
        "sweep: {observer.a1: [0.5, 7, 9]}\n",
        encoding="utf-8",
    )
    result = CliRunner().invoke(main, ["run", str(spec), "--out-dir", str(tmp_path / "out")])
    assert result.exit_code == 1, result.output
    lines = result.stderr.strip().splitlines()
    failed = [line for line in lines if not line.startswith("sweep: ")]
    assert failed == [f"check failed in base__observer.a1=0.5.mcap: {failed[0].split(': ', 1)[1]}"]
    assert [line for line in lines if line.startswith("sweep: ")] == [
        f"sweep: {done}/6 runs" for done in range(1, 7)
    ]
    assert "decay rate" in failed[0] and "< 7.13" in failed[0], failed
    assert result.stdout.strip().splitlines() == [
        f"6 runs: 5 ok, 1 failed -> {tmp_path / 'out' / 'sweep'}/ (index.json, index.csv)"
    ]
