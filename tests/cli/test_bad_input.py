"""Bad input, end to end: exit 2, one `Error:` line naming the file and the key or line and
what would be accepted, no traceback, and no output left under the final name."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from child_usage import run_measured
from click.testing import CliRunner
from diffobs.cli.main import main
from mcap.writer import Writer

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"
GOOD = (EXPERIMENTS / "paper_open_loop.yaml").read_text(encoding="utf-8")
EXCITATION = (EXPERIMENTS / "identify_excitation.yaml").read_text(encoding="utf-8")
CONTROLLER_LINE = 1 + next(
    i for i, line in enumerate(EXCITATION.splitlines()) if line.startswith("controller:")
)


def _spec(tmp: Path, text: str) -> Path:
    path = tmp / "spec.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def _replace(old: str, new: str):
    assert old in GOOD, old
    return lambda tmp: _spec(tmp, GOOD.replace(old, new, 1))


def _bytes(data: bytes, name: str = "spec.yaml"):
    def make(tmp: Path) -> Path:
        path = tmp / name
        path.write_bytes(data)
        return path

    return make


def _foreign_mcap(tmp: Path) -> Path:
    path = tmp / "foreign.mcap"
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="", library="not-diffobs")
        writer.finish()
    return path


def _corrupt_chunk(tmp: Path) -> Path:
    good = tmp / "good.mcap"
    CliRunner().invoke(main, ["run", str(EXPERIMENTS / "paper_open_loop.yaml"), "--set",
                              "duration=2", "--set", "checks=[]", "-o", str(good)])  # fmt: skip
    data = bytearray(good.read_bytes())
    # Walk the records (opcode u8, length u64) to the first Chunk (opcode 0x06) and flip its
    # uncompressed_crc (after start time, end time and uncompressed size, 3 × u64): the data
    # still decompresses, but no longer matches its CRC.
    offset = 8
    while data[offset] != 0x06:
        offset += 9 + int.from_bytes(data[offset + 1 : offset + 9], "little")
    data[offset + 9 + 24] ^= 0xFF
    bad = tmp / "bad.mcap"
    bad.write_bytes(bytes(data))
    good.unlink()
    return bad


SPEC = "run"  # rows run `diffobs run SPEC -o OUT` unless they name another command
CASES = {
    # name: (make the input, extra args, fragments of the one error line)
    "malformed-yaml": (
        lambda t: _spec(t, "name: [unclosed\n"),
        [],
        ["spec.yaml:", "not valid YAML"],
    ),
    "empty-file": (lambda t: _spec(t, ""), [], ["spec.yaml:1", "empty"]),
    "only-a-comment": (lambda t: _spec(t, "# nothing\n"), [], ["spec.yaml:1", "empty"]),
    "binary-file": (_bytes(b"\x89PNG\r\n\x1a\n\x00\x00"), [], ["spec.yaml:", "NUL"]),
    "latin-1": (_bytes("name: caf\xe9\n".encode("latin-1")), [], ["spec.yaml:1", "UTF-8"]),
    "list-not-mapping": (lambda t: _spec(t, "- a\n- b\n"), [], ["spec.yaml:1", "mapping", "list"]),
    "unknown-top-key": (
        _replace("seed: 1", "seed: 1\nsede: 2"),
        [],
        ["spec.yaml:", "sede", "did you mean seed?"],
    ),
    "unknown-deep-key": (
        _replace("  a3: 9", "  a3: 9\n  a33: 9"),
        [],
        ["observer.a33", "unknown key"],
    ),
    "wrong-type": (
        _replace("duration: 20.0", "duration: long"),
        [],
        ["duration", "expected a number"],
    ),
    "bool-for-number": (
        _replace("  a1: 7", "  a1: true"),
        [],
        ["observer.a1", "expected a number"],
    ),
    "nan": (_replace("  a1: 7", "  a1: .nan"), [], ["observer.a1", "not a finite number"]),
    "infinity": (_replace("  a3: 9", "  a3: .inf"), [], ["observer.a3", "not a finite number"]),
    "dt-zero": (_replace("dt: 1.0e-4", "dt: 0"), [], ["integrator.dt", "must be > 0"]),
    "duration-negative": (
        _replace("duration: 20.0", "duration: -1"),
        [],
        ["duration", "must be > 0"],
    ),
    "r_v-at-one": (_replace("r_v: 3}", "r_v: 1}"), [], ["initial.r_v", "must be > 1"]),
    "negative-noise": (_replace("std: 0.01", "std: -0.01"), [], ["noise.std", "≥ 0"]),
    "rate-not-fitting": (
        _replace("log: {rate_hz: 1000}", "log: {rate_hz: 3000}"),
        [],
        ["log.rate_hz", "whole number"],
    ),
    "unknown-kind": (
        _replace("kind: gaussian", "kind: pink"),
        [],
        ["noise.kind", "'gaussian', 'uniform', 'none'"],
    ),
    "unknown-controller": (
        _replace("kind: position-feedback", "kind: pid"),
        [],
        ["controller.kind", "accepted"],
    ),
    "angle-call": (
        _replace("theta: 0.5,", "theta: \"__import__('os').system('true')\","),
        [],
        ["initial.theta", "not an angle"],
    ),
    "angle-attribute": (
        _replace("theta: 0.5,", "theta: pi.real,"),
        [],
        ["initial.theta", "not an angle"],
    ),
    "angle-name": (_replace("theta: 0.5,", "theta: tau,"), [], ["initial.theta", "not an angle"]),
    "set-unknown-key": (
        lambda t: EXPERIMENTS / "paper_open_loop.yaml",
        ["--set", "noise.sdt=0"],
        ["--set noise.sdt=0", "unknown key"],
    ),
    "set-unparsable": (
        lambda t: EXPERIMENTS / "paper_open_loop.yaml",
        ["--set", "noise.std=[1,"],
        ["--set noise.std=[1,", "cannot read"],
    ),
    "set-no-equals": (
        lambda t: EXPERIMENTS / "paper_open_loop.yaml",
        ["--set", "noise.std"],
        ["KEY=VALUE"],
    ),
    "missing-spec": (lambda t: t / "nowhere.yaml", [], ["nowhere.yaml", "no such file"]),
    "extends-missing": (
        lambda t: _spec(t, "extends: gone.yaml\nname: x\n"),
        [],
        ["gone.yaml", "no such file"],
    ),
    "unwritable-output": (
        lambda t: EXPERIMENTS / "paper_open_loop.yaml",
        ["OUT_UNDER_FILE"],
        ["cannot write here"],
    ),
    "bad-check-signal": (
        _replace(
            "signal: observer_error.v_bar, after: 2.0", "signal: observer_error.vbar, after: 2.0"
        ),
        [],
        ["checks.0.signal", "accepted: v_bar"],
    ),
    "variant-named-base": (
        lambda t: _spec(
            t, f"extends: {EXPERIMENTS / 'paper_open_loop.yaml'}\nvariants: {{base: {{seed: 2}}}}\n"
        ),
        ["--out-dir", "OUT_DIR"],
        ["variants.base", "not 'base'"],
    ),
    # the excitation controller's band and rms (docs/design.md §Controllers)
    "excitation-band-reversed": (
        lambda t: _spec(t, EXCITATION.replace("band_hz: [0.05, 1.0]", "band_hz: [1.0, 0.05]")),
        [],
        [f"spec.yaml:{CONTROLLER_LINE}", "controller.band_hz", "needs 0 < lo < hi"],
    ),
    "excitation-no-u2-line": (
        lambda t: EXPERIMENTS / "identify_excitation.yaml",
        ["--set", "controller.band_hz=[0.5, 0.9]"],
        ["controller.band_hz", "u2's lines", "hi must be ≥ 2·lo"],
    ),
    "excitation-too-many-lines": (
        lambda t: EXPERIMENTS / "identify_excitation.yaml",
        ["--set", "controller.band_hz=[1.0e-4, 1.0]"],
        ["controller.band_hz", "7500 lines", "more than 2000"],
    ),
    "excitation-above-half-the-log-rate": (
        lambda t: EXPERIMENTS / "identify_excitation.yaml",
        ["--set", "log.rate_hz=100", "--set", "controller.band_hz=[0.05, 60]"],
        ["controller.band_hz", "below half the log rate"],
    ),
    "excitation-too-fast-for-dt": (
        lambda t: EXPERIMENTS / "identify_excitation.yaml",
        ["--set", "integrator.dt=1e-3", "--set", "controller.band_hz=[0.05, 20]"],
        ["controller.band_hz", "well below 1/dt", "10 Hz"],
    ),
    "excitation-negative-rms": (
        lambda t: EXPERIMENTS / "identify_excitation.yaml",
        ["--set", "controller.rms.u2=-0.1"],
        ["controller.rms.u2", "≥ 0"],
    ),
    # MCAP inputs of info and report
    "info-not-mcap": (_bytes(b"hello", "x.mcap"), ["info"], ["x.mcap", "not an MCAP"]),
    "info-empty": (_bytes(b"", "x.mcap"), ["info"], ["x.mcap", "empty file"]),
    "info-bad-crc": (_corrupt_chunk, ["info"], ["bad.mcap", "CRC does not match"]),
    "report-not-mcap": (_bytes(b"hello", "x.mcap"), ["report"], ["x.mcap", "not an MCAP"]),
    "report-empty": (_bytes(b"", "x.mcap"), ["report"], ["x.mcap", "empty file"]),
    "report-foreign": (_foreign_mcap, ["report"], ["foreign.mcap", "not a diffobs run"]),
    "report-bad-crc": (_corrupt_chunk, ["report"], ["bad.mcap", "CRC does not match"]),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_input_exits_2_with_one_clear_line(tmp_path, case):
    make, extra, fragments = CASES[case]
    target = make(tmp_path)
    out = tmp_path / "out.mcap"
    if extra[:1] in (["info"], ["report"]):
        args = [extra[0], str(target)] + (
            ["-o", str(tmp_path / "page.html")] if extra[0] == "report" else []
        )
    else:
        args = ["run", str(target)]
        extra = [str(tmp_path / "afile" / "x.mcap") if a == "OUT_UNDER_FILE" else a for a in extra]
        if "OUT_UNDER_FILE" in CASES[case][1]:
            (tmp_path / "afile").write_text("a file where a folder would be\n")
            args += ["-o", extra.pop()]
        elif "--out-dir" in extra:
            extra = [str(tmp_path / "runs") if a == "OUT_DIR" else a for a in extra]
        else:
            args += ["-o", str(out)]
        args += extra
    result = CliRunner().invoke(main, args)
    shown = (
        f"exit {result.exit_code} {result.exception!r}\n"
        f"--- stdout\n{result.stdout}--- stderr\n{result.stderr}"
    )
    assert result.exit_code == 2, shown
    assert "Traceback" not in result.output, shown
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), shown
    for fragment in fragments:
        assert fragment in lines[0], f"{fragment!r} missing\n{shown}"
    left = [p.name for p in tmp_path.rglob("*") if re.search(r"\.(mcap|html)(\.part)?$", p.name)]
    assert not (set(left) - {target.name}), left  # nothing written under a final name


def test_there_are_at_least_25_cases():
    assert len(CASES) >= 25


DIFFOBS = Path(sys.executable).parent / "diffobs"
BOMB = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{b}: &{b} [*{a}, *{a}, *{a}, *{a}, *{a}, *{a}, *{a}, *{a}, *{a}]\n"
    for a, b in zip("abcdefg", "bcdefgh", strict=True)
)  # eight levels, each nine references to the one above: 9^8 leaves if expanded


@pytest.mark.parametrize("command", ["validate", "run"])
def test_a_yaml_alias_bomb_is_refused_at_once(tmp_path, command):
    """Refused at its first anchor, in bounded CPU time and memory (the child's own usage),
    exit 2, one line naming the file and line; nothing is written."""
    spec = tmp_path / "bomb.yaml"
    spec.write_text(BOMB, encoding="utf-8")
    out = ["--out-dir", str(tmp_path / "out")] if command == "run" else []
    result = run_measured([str(DIFFOBS), command, str(spec), *out])
    assert result["code"] == 2, result["stderr"]
    assert result["stderr"].strip() == (
        f"Error: {spec}:1: YAML anchor &a is not accepted in a spec: write the value out "
        "(or share it with `extends:`)"
    )
    # the interpreter and its imports, no expansion
    assert result["cpu_s"] < 10.0 and result["max_rss_kb"] < 1_000_000, result
    assert not (tmp_path / "out").exists()


def test_an_alias_in_a_set_value_is_refused(tmp_path):
    result = subprocess.run(
        [str(DIFFOBS), "validate", str(EXPERIMENTS / "paper_open_loop.yaml"), "--set",
         "noise=&n {kind: none}"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert result.returncode == 2, result.stderr
    assert result.stderr.startswith("Error: --set noise=&n {kind: none}:1: YAML anchor &n"), (
        result.stderr
    )
