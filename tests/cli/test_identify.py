"""``diffobs identify`` end to end on the shipped excitation run (60 s, the paper's robot,
independent pose noise σ = 0.01): the fit as issue 28 asks, FIT.yaml as a spec, the same fit
from a ROS 2 bag of the run, a result that does not depend on the spec's guesses, and the
loop closed: the observer on FIT.yaml as good as on the truth."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from diffobs.cli.main import main
from diffobs.core import load_spec
from diffobs.reports.read.runfile import open_run
from ros2_bag import joint_state, pose_stamped, write_bag

SPEC = Path(__file__).resolve().parents[2] / "experiments" / "identify_excitation.yaml"
TRUTH = {"robot": {"mass": 5.64, "inertia": 3.115},
         "friction": {"fv1": 0.15, "fv2": 0.14, "alpha1": 120, "fw1": 0.13, "fw2": 0.15,
                      "alpha2": 110}}  # fmt: skip
JOINTS = ("right_wheel_joint", "left_wheel_joint")


def invoke(*args):
    result = CliRunner().invoke(main, [str(a) for a in args])
    return result


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("identify") / "excitation.mcap"
    result = invoke("run", SPEC, "-q", "-o", out)
    assert result.exit_code == 0, result.output
    return out


@pytest.fixture(scope="module")
def fitted(run) -> tuple[Path, str]:
    out = run.with_name("fit.yaml")
    result = invoke(
        "identify", run, "--spec", SPEC, "-o", out, "--report", run.with_name("fit.html")
    )
    assert result.exit_code == 0, result.output
    return out, result.output


def _values(path: Path) -> dict[str, float]:
    data = yaml.safe_load(path.read_text())
    return {f"{s}.{k}": v for s in ("robot", "friction") for k, v in data.get(s, {}).items()}


@pytest.mark.slow
def test_the_fit_recovers_the_runs_robot(fitted):
    path, printed = fitted
    values = _values(path)
    assert len(values) == 8, values  # every parameter determined
    for key, got in values.items():
        section, name = key.split(".")
        rel = abs(got / TRUTH[section][name] - 1)
        bar = 0.01 if section == "robot" else 0.10 if "alpha" in name else 0.05
        assert rel <= bar, (key, got, rel)
    assert "χ²ᵣ" in printed and "reversals" in printed and "condition" in printed


def test_each_value_carries_its_uncertainty_and_is_within_3_se(fitted):
    path, _ = fitted
    for line in path.read_text().splitlines():
        if line.startswith("  ") and ":" in line:
            key, rest = line.strip().split(":", 1)
            value, comment = rest.split("#", 1)
            se = float(comment.split("±")[1].split()[0])
            section = "robot" if key in ("mass", "inertia") else "friction"
            assert abs(float(value) - TRUTH[section][key]) <= 3 * se, (key, value, se)
            if key.startswith("alpha"):
                assert "profile interval" in comment


def test_fit_yaml_is_a_spec_that_extends_the_one_identified_with(fitted):
    path, _ = fitted
    spec = load_spec(path).spec
    values = _values(path)
    assert spec.robot.mass == values["robot.mass"]
    assert spec.friction.alpha1 == values["friction.alpha1"]
    assert spec.controller.kind == "excitation"  # the rest is the base spec's
    assert invoke("validate", path).exit_code == 0
    page = path.with_name("fit.html").read_text()
    assert "robot.mass" in page and page.count("<svg") == 3


@pytest.mark.slow
@pytest.mark.parametrize("factor", [0.5, 2.0])
def test_the_specs_guesses_do_not_change_the_fit(run, fitted, factor, tmp_path):
    sets = []
    for section, values in TRUTH.items():
        for key, value in values.items():
            sets += ["--set", f"{section}.{key}={value * factor}"]
    out = tmp_path / "fit.yaml"
    result = invoke("identify", run, "--spec", SPEC, *sets, "-q", "-o", out)
    assert result.exit_code == 0, result.output
    assert _values(out) == _values(fitted[0])


@pytest.mark.slow
def test_a_ros2_bag_of_the_run_gives_the_same_fit(run, fitted, tmp_path):
    signals = open_run(run)
    m, c = signals.signals("/robot/measurement"), signals.signals("/control")
    stamps = 1_760_000_000_000_000_000 + np.rint(m["t"] * 1e9).astype(np.int64)
    messages = []
    for i, stamp in enumerate(stamps):
        stamp = int(stamp)
        messages += [
            ("/mocap/pose", "geometry_msgs/msg/PoseStamped", stamp + 2_000_000,
             pose_stamped(stamp, m["x"][i], m["y"][i], m["theta"][i])),
            ("/joint_states", "sensor_msgs/msg/JointState", stamp + 1_000_000,
             joint_state(stamp, {JOINTS[0]: c["tau1"][i], JOINTS[1]: c["tau2"][i]})),
        ]  # fmt: skip
    messages.sort(key=lambda e: e[2])
    bag = write_bag(tmp_path / "robot.mcap", messages)
    out = tmp_path / "fit.yaml"
    result = invoke("identify", bag, "--spec", SPEC, "--pose", "/mocap/pose", "--effort",
                    "/joint_states", "--joints", ",".join(JOINTS), "-q", "-o", out)  # fmt: skip
    assert result.exit_code == 0, result.output
    ours, theirs = _values(fitted[0]), _values(out)
    assert ours.keys() == theirs.keys()
    for key in ours:  # the yaw wrapped to (−π, π] and made continuous again: same numbers
        assert theirs[key] == pytest.approx(ours[key], rel=1e-6), key


def _late_rms(path: Path) -> np.ndarray:
    e = open_run(path).signals("/observer/error")
    late = e["t"] >= e["t"][-1] / 2
    return np.array([np.sqrt(np.mean(e[k][late] ** 2)) for k in ("v_bar", "omega_bar")])


@pytest.mark.slow
def test_the_loop_closes(run, fitted, tmp_path):
    """The observer over the log with FIT.yaml: late errors within 1.2× of the truth's."""
    true_out, fit_out = tmp_path / "true.mcap", tmp_path / "fit.mcap"
    for spec, out in ((SPEC, true_out), (fitted[0], fit_out)):
        result = invoke("estimate", run, "--spec", spec, "-q", "-o", out)
        assert result.exit_code in (0, 1), result.output
    ratio = _late_rms(fit_out) / _late_rms(true_out)
    assert (ratio <= 1.2).all(), ratio


def test_bad_fixes_are_refused_in_one_line(run, tmp_path):
    for fix, said in (("friction.beta=1", "expected KEY=VALUE"), ("robot.mass=-1", "positive"),
                      ("friction.fv1=abc", "not a number")):  # fmt: skip
        result = invoke("identify", run, "--spec", SPEC, "--fix", fix, "-o", tmp_path / "f.yaml")
        assert result.exit_code == 2 and said in result.output, result.output
        assert result.output.count("Error:") == 1 and not (tmp_path / "f.yaml").exists()


@pytest.mark.slow
def test_a_fixed_value_is_written_as_held(run, tmp_path):
    out = tmp_path / "fit.yaml"
    result = invoke(
        "identify", run, "--spec", SPEC, "--fix", "friction.alpha1=120", "-q", "-o", out
    )
    assert result.exit_code == 0, result.output
    line = next(x for x in out.read_text().splitlines() if x.strip().startswith("alpha1:"))
    assert "120" in line and "held (--fix)" in line


@pytest.mark.slow
def test_friction_half_and_one_and_a_half_of_the_papers_is_recovered(tmp_path):
    """The run's friction at ×1.5 and ×0.5 of the paper's, coefficient by coefficient, the
    spec's own (the paper's) only a guess: every value within 3 SE of the truth, the mass
    and inertia within 1 %. Halving fv2 and fω1 weakens what this excitation tells of α1 and
    fω1 (their SE is ~10 % and ~15 % here, against ~2.5 % at the paper's friction), so the
    per-cent bars of the paper's case are asserted only where the SE allows them: the
    errors are honest, not small (tests/core/identify/test_identify.py meets all the bars
    on an independent log with this friction)."""
    changed = {"fv1": 0.225, "fv2": 0.07, "alpha1": 180.0, "fw1": 0.065, "fw2": 0.225,
               "alpha2": 55.0}  # fmt: skip
    sets = [a for k, v in changed.items() for a in ("--set", f"friction.{k}={v}")]
    log, out = tmp_path / "changed.mcap", tmp_path / "fit.yaml"
    assert invoke("run", SPEC, *sets, "-q", "-o", log).exit_code == 0
    result = invoke("identify", log, "--spec", SPEC, "-q", "-o", out)
    assert result.exit_code == 0, result.output
    truth = {**{f"robot.{k}": v for k, v in TRUTH["robot"].items()},
             **{f"friction.{k}": v for k, v in changed.items()}}  # fmt: skip
    values = _values(out)
    assert values.keys() == truth.keys(), values
    for key in ("robot.mass", "robot.inertia"):
        assert abs(values[key] / truth[key] - 1) <= 0.01, (key, values[key])
    for line in out.read_text().splitlines():
        if line.startswith("  ") and "±" in line:
            key = line.split(":")[0].strip()
            full = next(k for k in truth if k.endswith("." + key))
            se = float(line.split("±")[1].split()[0])
            got = values[full]
            assert abs(got - truth[full]) <= 3 * se, (full, got, truth[full], se)
            bar = 0.01 if full.startswith("robot.") else 0.10 if "alpha" in full else 0.05
            if 3 * se <= bar * truth[full]:  # the bar is within what the log determines
                assert abs(got / truth[full] - 1) <= bar, (full, got, truth[full])


def test_a_log_without_torques_is_refused(tmp_path):
    log = tmp_path / "still.mcap"
    still = ["--set", "controller.rms.u1=0", "--set", "controller.rms.u2=0"]
    assert invoke("run", SPEC, "--set", "duration=2", *still, "-q", "-o", log).exit_code == 0
    result = invoke("identify", log, "--spec", SPEC, "-o", tmp_path / "fit.yaml")
    assert result.exit_code == 2 and "torques are zero" in result.output, result.output
    assert result.output.count("Error:") == 1 and not (tmp_path / "fit.yaml").exists()


def test_a_pose_that_does_not_move_is_refused(run, tmp_path):
    c = open_run(run).signals("/control")
    stamps = np.rint(c["t"][:3000] * 1e9).astype(np.int64)
    messages = []
    for i, stamp in enumerate(stamps):
        stamp = int(stamp)
        messages += [
            ("/mocap/pose", "geometry_msgs/msg/PoseStamped", stamp, pose_stamped(stamp, 1, 2, 0.5)),
            ("/joint_states", "sensor_msgs/msg/JointState", stamp,
             joint_state(stamp, {JOINTS[0]: c["tau1"][i], JOINTS[1]: c["tau2"][i]})),
        ]  # fmt: skip
    bag = write_bag(tmp_path / "parked.mcap", messages)
    result = invoke("identify", bag, "--spec", SPEC, "--pose", "/mocap/pose", "--effort",
                    "/joint_states", "-o", tmp_path / "fit.yaml")  # fmt: skip
    assert result.exit_code == 2 and "moves no more than its noise" in result.output, result.output


def test_a_log_too_short_to_fit_fails_without_a_fit_yaml(tmp_path):
    """0.2 s of log: output error finds no finite fit, and says so (exit 1, as a diverged
    run), rather than writing numbers."""
    log = tmp_path / "short.mcap"
    assert invoke("run", SPEC, "--set", "duration=0.2", "-q", "-o", log).exit_code == 0
    result = invoke("identify", log, "--spec", SPEC, "-q", "-o", tmp_path / "fit.yaml")
    assert result.exit_code == 1 and "output error" in result.output, result.output
    assert result.output.count("Error:") == 1 and not (tmp_path / "fit.yaml").exists()


def test_the_report_may_not_overwrite_fit_yaml(run, tmp_path):
    out = tmp_path / "fit.yaml"
    result = invoke("identify", run, "--spec", SPEC, "-o", out, "--report", out)
    assert result.exit_code == 2 and "FIT.yaml's path" in result.output, result.output


@pytest.mark.slow
def test_the_python_api_holds_numpy_values(run, tmp_path):
    import diffobs

    fit = diffobs.identify(run, SPEC, fix={"friction.alpha1": np.float64(120.0)},
                           out=tmp_path / "fit.yaml")  # fmt: skip
    assert fit.held == {"friction.alpha1": 120.0}
    assert "friction.alpha1" not in fit.values and (tmp_path / "fit.yaml").exists()
    assert abs(fit.values["robot.mass"] / 5.64 - 1) < 0.01
