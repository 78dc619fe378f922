"""The spec loader (core/spec/load.py, model.py, messages.py, yaml_source.py, angles.py).

Good specs load with the paper's values; every bad spec is one SpecError that starts with
``file:line`` (or the ``--set`` option), names the dotted key and says what would be accepted.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import pytest
from diffobs.core import LoadedSpec, SpecError, load_spec, spec_json_schema
from diffobs.core.spec.angles import parse_angle
from diffobs.core.spec.yaml_source import load_yaml

EXAMPLES = Path(__file__).resolve().parents[3] / "experiments"

# Paper values (the paper's section IV; docs/design.md §Paper values).
PAPER_ROBOT = {"mass": 5.64, "inertia": 3.115, "wheel_radius": 0.09, "half_axle": 0.157}
PAPER_FRICTION = {"fv1": 0.15, "fv2": 0.14, "alpha1": 120, "fw1": 0.13, "fw2": 0.15, "alpha2": 110}
PAPER_OBSERVER = {"a1": 7, "a3": 9, "lambda5": 4}
PAPER_OBSERVER_INITIAL = {"v_I": 0.5, "omega_I": 0.5, "theta_hat": 0.6, "r_v": 3}

# A good spec written one leaf per line, so each row below can point at the line it breaks.
# Closed-loop controller (a target with angles) and Gaussian noise, so both can be broken.
BASE = """\
name: probe
description: a spec the tests break one line at a time
duration: 1.0
seed: 1
integrator:
  method: rk4
  dt: 1.0e-4
log:
  rate_hz: 1000
robot:
  mass: 5.64
  inertia: 3.115
  wheel_radius: 0.09
  half_axle: 0.157
friction:
  fv1: 0.15
  fv2: 0.14
  alpha1: 120
  fw1: 0.13
  fw2: 0.15
  alpha2: 110
observer:
  a1: 7
  a3: 9
  lambda5: 4
  coulomb: true
  dynamic_scaling: true
  friction: plant
controller:
  kind: output-feedback
  target:
    x: 4
    y: 3
    theta: -pi/6
  gains:
    p_v: 1
    d_v: 2
    p_omega: 1
    d_omega: 2
    K_I: 20
  excitation:
    kind: sin
    amplitude: 1
    omega: 0.5
    phase: 0
  friction_compensation: true
noise:
  kind: gaussian
  std: 0.01
  rate_hz: 1000
  targets: [x, y, theta]
  shared: true
initial:
  x: 0.1
  y: 0.2
  theta: 0.5
  v: 0
  omega: 0
  v_I: 0.5
  omega_I: 0.5
  theta_hat: 0.6
  r_v: 3
"""

MARK = "  # <- bad"  # a YAML comment on the line the error must point at


def edit(old: str, new: str) -> str:
    """BASE with its one occurrence of ``old`` replaced by ``new``."""
    assert BASE.count(old) == 1, f"{old!r} must occur exactly once in BASE"
    return BASE.replace(old, new)


def marked_line(text: str | bytes) -> int:
    if isinstance(text, bytes):
        text = text.decode("utf-8", "replace")
    lines = [i for i, line in enumerate(text.splitlines(), 1) if line.endswith(MARK)]
    assert len(lines) == 1, f"a row must mark exactly one line, marked {lines}"
    return lines[0]


@dataclass(frozen=True)
class Bad:
    """One bad spec: its text (or ``--set`` patches of BASE) and what the error must say."""

    text: str | bytes
    key: str | None  # the dotted key the message names (None: the file as a whole)
    says: tuple[str, ...]  # fragments of the message: what is wrong, what would be accepted
    sets: tuple[str, ...] = ()
    line: int | None = None  # None: the line carrying MARK


def bad(text, key, *says, sets=(), line=None):
    return Bad(text, key, tuple(says), tuple(sets), line)


TOP_KEYS = (
    "name, description, duration, seed, integrator, log, robot, friction, observer, "
    "controller, noise, initial"
)
NOT_AN_ANGLE = "only numbers, pi, + - * / ** and parentheses are accepted"
NON_UTF8 = edit("  mass: 5.64", "  mass: 5.64 @@" + MARK).encode().replace(b"@@", b"\xff\xfe")

BAD_SPECS = {
    # --- the file as a whole
    "malformed-yaml": bad(edit("  mass: 5.64", "  mass: 5.64: 3" + MARK), None, "not valid YAML"),
    "malformed-yaml-tab": bad(edit("  mass: 5.64", "\tmass: 5.64" + MARK), None, "not valid YAML"),
    "empty-file": bad("", None, "empty", "a spec is a YAML mapping", line=1),
    "only-comments": bad("# nothing here\n", None, "a spec is a YAML mapping", line=1),
    "list-not-mapping": bad(
        "- name: probe" + MARK + "\n- seed: 1\n", None, "a spec is a YAML mapping", "not a list"
    ),
    "nul-bytes": bad(edit("  mass: 5.64", "  mass: 5.\x0064" + MARK), None, "NUL"),
    "binary-not-utf8": bad(NON_UTF8, None, "not UTF-8 text"),
    # --- keys
    "unknown-top-key": bad(
        edit("seed: 1", "seed: 1\nsed: 2" + MARK), "sed", "unknown key; did you mean seed?"
    ),
    "unknown-nested-key": bad(
        edit("  a3: 9", "  a3: 9\n  a4: 9" + MARK),
        "observer.a4",
        "unknown key; accepted here: kind, a1, a3, lambda5, coulomb, dynamic_scaling, friction",
    ),
    "unknown-deep-key": bad(
        edit("    y: 3", "    y: 3\n    z: 3" + MARK),
        "controller.target.z",
        "unknown key; accepted here: x, y, theta",
    ),
    "unknown-noise-key": bad(
        edit("  std: 0.01", "  std: 0.01\n  sdt: 0.01" + MARK),
        "noise.sdt",
        "unknown key; accepted here:",
        "std",
        "rate_hz",
        "targets",
    ),
    "key-twice": bad(
        edit("  a3: 9", "  a3: 9\n  a3: 10" + MARK), "observer.a3", "given twice (first on line"
    ),
    "top-key-twice": bad(BASE + "seed: 2" + MARK + "\n", "seed", "given twice (first on line 4)"),
    "missing-key": bad(
        edit("robot:\n  mass: 5.64\n", "robot:" + MARK + "\n"),
        "robot.mass",
        "required key is missing",
    ),
    "missing-top-key": bad(edit("seed: 1\n", ""), "seed", "required key is missing", line=1),
    "non-string-key": bad(edit("seed: 1", "seed: 1\n1: 2" + MARK), "1", "string"),
    # --- types
    "mapping-is-list": bad(
        edit(
            "robot:\n  mass: 5.64\n  inertia: 3.115\n  wheel_radius: 0.09\n  half_axle: 0.157\n",
            "robot: [5.64, 3.115]" + MARK + "\n",
        ),
        "robot",
        "expected a mapping of keys",
    ),
    "string-for-number": bad(
        edit("  mass: 5.64", "  mass: heavy" + MARK), "robot.mass", "expected a number, got 'heavy'"
    ),
    "quoted-number": bad(
        edit("  mass: 5.64", "  mass: '5.64'" + MARK), "robot.mass", "expected a number"
    ),
    "number-for-bool": bad(
        edit("  coulomb: true", "  coulomb: 1" + MARK),
        "observer.coulomb",
        "expected true or false, got 1",
    ),
    "bool-for-number": bad(
        edit("  a1: 7", "  a1: true" + MARK), "observer.a1", "expected a number, got True"
    ),
    "float-seed": bad(edit("seed: 1", "seed: 1.5" + MARK), "seed", "expected a whole number"),
    "nan": bad(edit("  a3: 9", "  a3: .nan" + MARK), "observer.a3", "nan is not a finite number"),
    "inf": bad(
        edit("  std: 0.01", "  std: .inf" + MARK), "noise.std", "inf is not a finite number"
    ),
    "minus-inf": bad(
        edit("  x: 0.1", "  x: -.inf" + MARK), "initial.x", "-inf is not a finite number"
    ),
    # --- ranges
    "dt-zero": bad(edit("  dt: 1.0e-4", "  dt: 0" + MARK), "integrator.dt", "must be > 0"),
    "dt-negative": bad(edit("  dt: 1.0e-4", "  dt: -1e-4" + MARK), "integrator.dt", "must be > 0"),
    "duration-zero": bad(edit("duration: 1.0", "duration: 0" + MARK), "duration", "must be > 0"),
    "duration-negative": bad(
        edit("duration: 1.0", "duration: -2" + MARK), "duration", "must be > 0"
    ),
    "r_v-equal-1": bad(edit("  r_v: 3", "  r_v: 1" + MARK), "initial.r_v", "must be > 1"),
    "r_v-below-1": bad(edit("  r_v: 3", "  r_v: 0.5" + MARK), "initial.r_v", "must be > 1"),
    "noise-std-negative": bad(
        edit("  std: 0.01", "  std: -0.01" + MARK), "noise.std", "must be ≥ 0"
    ),
    # --- timing rules across keys
    "log-rate-misfits-dt": bad(
        edit("log:\n  rate_hz: 1000", "log:\n  rate_hz: 3000" + MARK),
        "log.rate_hz",
        "does not fit the step dt",
        "must be a whole number, e.g.",
    ),
    "log-rate-subnormal": bad(  # 1/(dt·rate) overflows to inf (found by the property test)
        edit("log:\n  rate_hz: 1000", "log:\n  rate_hz: 2.2250738585e-313" + MARK),
        "log.rate_hz",
        "does not fit the step dt",
    ),
    "noise-rate-underflows": bad(  # dt·rate underflows to 0
        edit("  rate_hz: 1000\n  targets", "  rate_hz: 1.0e-320" + MARK + "\n  targets"),
        "noise.rate_hz",
        "does not fit the step dt",
    ),
    "dt-overflows-ns": bad(
        edit("  dt: 1.0e-4", "  dt: 1.0e300" + MARK),
        "integrator.dt",
        "not a whole number of nanoseconds from 1 ns to 1e9 s",
    ),
    "noise-rate-misfits-dt": bad(
        edit("  rate_hz: 1000\n  targets", "  rate_hz: 700" + MARK + "\n  targets"),
        "noise.rate_hz",
        "does not fit the step dt",
        "must be a whole number, e.g.",
    ),
    "duration-not-log-multiple": bad(
        edit("duration: 1.0", "duration: 1.0005" + MARK),
        "duration",
        "not a whole number of log periods",
    ),
    # --- kinds and names
    "unknown-controller-kind": bad(
        edit("controller:\n  kind: output-feedback", "controller:\n  kind: pid" + MARK),
        "controller.kind",
        "unknown kind 'pid'",
        "accepted: 'position-feedback', 'output-feedback', 'state-feedback'",
    ),
    "unknown-noise-kind": bad(
        edit("noise:\n  kind: gaussian", "noise:\n  kind: pink" + MARK),
        "noise.kind",
        "unknown kind 'pink'",
        "accepted: 'gaussian', 'uniform', 'none'",
    ),
    "noise-without-kind": bad(
        edit("noise:\n  kind: gaussian\n", "noise:" + MARK + "\n"),
        "noise.kind",
        "'gaussian', 'uniform', 'none'",
    ),
    "bad-name": bad(edit("name: probe", "name: Probe_1" + MARK), "name", "must match ^[a-z0-9-]+$"),
    # --- angles
    "angle-import": bad(
        edit("    theta: -pi/6", "    theta: __import__('os').system('true')" + MARK),
        "controller.target.theta",
        NOT_AN_ANGLE,
    ),
    "angle-attribute": bad(
        edit("    theta: -pi/6", "    theta: pi.real" + MARK),
        "controller.target.theta",
        NOT_AN_ANGLE,
    ),
    "angle-call": bad(
        edit("    theta: -pi/6", "    theta: abs(1)" + MARK),
        "controller.target.theta",
        NOT_AN_ANGLE,
    ),
    "angle-name": bad(
        edit("    theta: -pi/6", "    theta: x" + MARK), "controller.target.theta", NOT_AN_ANGLE
    ),
    "angle-division-by-zero": bad(
        edit("    theta: -pi/6", "    theta: pi/0" + MARK),
        "controller.target.theta",
        "does not evaluate to a finite number",
    ),
    "initial-angle-division-by-zero": bad(
        edit("  theta_hat: 0.6", "  theta_hat: 1/(pi-pi)" + MARK),
        "initial.theta_hat",
        "does not evaluate to a finite number",
    ),
    # --- noise targets, observer friction
    "target-twice": bad(
        edit("  targets: [x, y, theta]", "  targets: [x, y, x]" + MARK),
        "noise.targets",
        "each target at most once",
    ),
    "observer-friction-unknown-word": bad(
        edit("  friction: plant", "  friction: measured" + MARK),
        "observer.friction",
        "expected 'plant' or a mapping",
    ),
    "observer-friction-number": bad(
        edit("  friction: plant", "  friction: 3" + MARK), "observer.friction", "'plant'", "mapping"
    ),
    "observer-friction-mapping-missing-key": bad(
        edit(
            "  friction: plant",
            "  friction: {fv1: 0.15, alpha1: 120, fw1: 0.13, fw2: 0.15, alpha2: 110}" + MARK,
        ),
        "observer.friction.fv2",
        "required key is missing",
    ),
    # --- --set patches of the good BASE
    "set-unknown-key": bad(
        BASE, "bogus", f"unknown key; accepted here: {TOP_KEYS}", sets=["bogus=1"]
    ),
    "set-unknown-nested-key": bad(
        BASE, "observer.bogus", "accepted here: kind, a1, a3, lambda5", sets=["observer.bogus=1"]
    ),
    "set-without-equals": bad(BASE, None, "expected KEY=VALUE", sets=["noise.std"]),
    "set-into-non-mapping": bad(
        BASE, "robot.mass.x", "robot.mass is 5.64, not a mapping", sets=["robot.mass.x=1"]
    ),
    "set-wrong-type": bad(
        BASE, "noise.std", "expected a number, got 'abc'", sets=["noise.std=abc"]
    ),
    "set-out-of-range": bad(BASE, "duration", "must be > 0", sets=["duration=0"]),
    # --- observers: a kind of the registry, its own keys and initial keys
    "observer-unknown-kind": bad(
        edit("  a1: 7", "  kind: kalman" + MARK + "\n  a1: 7"),
        "observer.kind",
        "unknown kind 'kalman'; accepted: 'immersion-invariance', 'finite-difference'",
    ),
    "observer-key-of-another-kind": bad(
        BASE,
        "observer.a1",
        "unknown key; accepted here: kind, cutoff_hz",
        sets=["observer={kind: finite-difference, cutoff_hz: 20, a1: 7}"],
    ),
    "finite-difference-without-cutoff": bad(
        BASE,
        "observer.cutoff_hz",
        "required key is missing",
        sets=["observer.kind=finite-difference"],
    ),
    "check-per-not-a-number": bad(
        BASE + "checks:\n  - signal: observer_error.v_bar\n    max_abs: 40\n"
        "    per: noise.level" + MARK + "\n",
        "checks.0.per",
        "noise.level is not a number of this spec",
        "accepted: a dotted key whose value is a number",
    ),
    "check-plus-without-per": bad(
        BASE + "checks:\n  - signal: observer_error.v_bar" + MARK + "\n    max_abs: 40\n"
        "    plus: 1.0e-6\n",
        "checks.0",
        "plus adds to a bound scaled by per: give per",
    ),
    "observer-initial-key-missing": bad(
        edit("  r_v: 3\n", ""),
        "initial.r_v",
        "required key is missing: the immersion-invariance observer starts from it",
        line=BASE.splitlines().index("initial:") + 1,  # the mapping that lacks it
    ),
}


@pytest.mark.parametrize("case", BAD_SPECS.values(), ids=BAD_SPECS.keys())
def test_bad_spec_is_one_clear_error(case: Bad, tmp_path: Path) -> None:
    path = tmp_path / "spec.yaml"
    if isinstance(case.text, bytes):
        path.write_bytes(case.text)
    else:
        path.write_text(case.text, encoding="utf-8")
    with pytest.raises(SpecError) as info:
        load_spec(path, case.sets)
    message = str(info.value)
    if case.sets:
        where = f"--set {case.sets[-1]}"
    else:
        line = case.line if case.line is not None else marked_line(case.text)
        where = f"{path}:{line}"
    head = f"{where}: {case.key}: " if case.key else f"{where}: "
    assert message.startswith(head), f"expected the message to start with {head!r}, got {message!r}"
    assert info.value.key == case.key, f"SpecError.key {info.value.key!r}, message {message!r}"
    for fragment in case.says:
        assert fragment in message, f"{fragment!r} not in {message!r}"
    assert "\n" not in message, f"one line, got {message!r}"


def test_table_has_enough_rows() -> None:
    assert len(BAD_SPECS) >= 25


def test_base_spec_is_good(tmp_path: Path) -> None:
    path = tmp_path / "spec.yaml"
    path.write_text(BASE, encoding="utf-8")
    spec = load_spec(path).spec
    assert spec.name == "probe"
    assert spec.controller.target.theta == -math.pi / 6


# --- the shipped specs carry the paper's values


def _check_paper_common(spec) -> None:
    assert spec.robot.model_dump() == PAPER_ROBOT
    assert spec.friction.model_dump() == PAPER_FRICTION
    assert spec.observer.a1 == 7 and spec.observer.a3 == 9 and spec.observer.lambda5 == 4
    assert spec.observer.coulomb is True and spec.observer.dynamic_scaling is True
    assert spec.observer.friction == "plant"
    assert spec.observer_friction == spec.friction
    initial = spec.initial
    assert {k: getattr(initial, k) for k in PAPER_OBSERVER_INITIAL} == PAPER_OBSERVER_INITIAL
    assert (initial.theta, initial.v, initial.omega) == (0.5, 0.0, 0.0)


def test_paper_open_loop_has_the_paper_values(paper_open_loop_path: Path) -> None:
    loaded = load_spec(paper_open_loop_path)
    spec = loaded.spec
    assert isinstance(loaded, LoadedSpec) and loaded.overrides == ()
    assert loaded.text == paper_open_loop_path.read_text(encoding="utf-8")
    assert spec.name == "paper-open-loop"
    _check_paper_common(spec)
    assert spec.robot.mass == 5.64
    assert spec.controller.kind == "position-feedback"
    assert (spec.controller.kx, spec.controller.kc) == (4, 3.75)  # section IV-A
    assert (spec.initial.x, spec.initial.y) == (0.1, 0.3)
    assert spec.noise.kind == "gaussian"
    assert spec.noise.targets == ("x", "y", "theta") and spec.noise.shared is True


def test_paper_closed_loop_has_the_paper_values(paper_closed_loop_path: Path) -> None:
    spec = load_spec(paper_closed_loop_path).spec
    assert spec.name == "paper-closed-loop"
    _check_paper_common(spec)
    assert spec.controller.kind == "output-feedback"
    assert (spec.initial.x, spec.initial.y) == (0.1, 0.2)  # section IV-B
    target = spec.controller.target
    assert (target.x, target.y) == (4, 3)
    assert abs(target.theta - (-math.pi / 6)) <= 1e-15, target.theta


# --- angles


GOOD_ANGLES = {
    "-pi/6": -math.pi / 6,
    "2*pi/3": 2 * math.pi / 3,
    "(pi)": math.pi,
    "1e-1": 1e-1,
    "pi**2": math.pi**2,
    " pi / 4 ": math.pi / 4,
    "-0.5": -0.5,
}


@pytest.mark.parametrize(("text", "value"), GOOD_ANGLES.items(), ids=GOOD_ANGLES.keys())
def test_good_angle_evaluates_exactly(text: str, value: float) -> None:
    assert parse_angle(text) == value


@pytest.mark.parametrize(("text", "value"), GOOD_ANGLES.items(), ids=GOOD_ANGLES.keys())
def test_good_angle_in_a_spec(text: str, value: float, tmp_path: Path) -> None:
    path = tmp_path / "spec.yaml"
    path.write_text(edit("    theta: -pi/6", f"    theta: '{text}'"), encoding="utf-8")
    assert load_spec(path).spec.controller.target.theta == value


@pytest.mark.parametrize(
    "text",
    [
        "__import__('os')",
        "pi.real",
        "abs(1)",
        "x",
        "pi/0",
        "9**99",
        "[pi]",
        "pi if 1 else 0",
        "'pi'",
        "True",
        "",
    ],
)
def test_bad_angle_is_a_value_error(text: str) -> None:
    with pytest.raises(ValueError):
        parse_angle(text)


# --- YAML 1.2 numbers


def test_exponent_without_dot_is_a_float(tmp_path: Path) -> None:
    path = tmp_path / "spec.yaml"
    path.write_text(edit("  dt: 1.0e-4", "  dt: 1e-4"), encoding="utf-8")
    dt = load_spec(path).spec.integrator.dt
    assert isinstance(dt, float) and dt == 1e-4


def test_yaml_source_reads_yaml_1_2_floats() -> None:
    data, lines = load_yaml("a: 1e-4\nb: 5E3\nc: 1\nd: 1.0e-4\n", "f.yaml")
    assert data == {"a": 1e-4, "b": 5e3, "c": 1, "d": 1e-4}
    assert [type(data[k]) for k in "abcd"] == [float, float, int, float]
    assert lines[("b",)] == 2


# --- --set patches


def test_set_patches_values(paper_open_loop_path: Path) -> None:
    overrides = ("noise.std=0", "observer.coulomb=false", "duration=1")
    loaded = load_spec(paper_open_loop_path, overrides)
    assert loaded.spec.noise.std == 0.0 and isinstance(loaded.spec.noise.std, float)
    assert loaded.spec.observer.coulomb is False
    assert loaded.spec.duration == 1.0
    assert loaded.overrides == overrides
    assert loaded.spec.observer.a3 == 9  # the rest untouched
    assert load_spec(paper_open_loop_path).spec.noise.std == 0.01  # the file untouched


def test_set_can_patch_a_list_and_a_whole_mapping(paper_open_loop_path: Path) -> None:
    loaded = load_spec(paper_open_loop_path, ["noise.targets=[theta]", "noise={kind: none}"])
    assert loaded.spec.noise.kind == "none"
    loaded = load_spec(paper_open_loop_path, ["noise.targets=[theta]"])
    assert loaded.spec.noise.targets == ("theta",)


# --- the JSON Schema documents units, and validates every shipped spec


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.yaml")), ids=lambda p: p.name)
def test_the_schema_validates_every_shipped_spec(path: Path) -> None:
    import jsonschema
    import yaml

    schema = spec_json_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    assert [e.message for e in validator.iter_errors(yaml.safe_load(path.read_text()))] == []
    broken = {**yaml.safe_load(path.read_text()), "duraton": 1}
    assert any("duraton" in e.message for e in validator.iter_errors(broken))


@pytest.mark.parametrize("model", ["Robot", "Friction", "Integrator"])
def test_schema_numeric_leaves_carry_a_unit(model: str) -> None:
    schema = spec_json_schema()
    properties = schema["$defs"][model]["properties"]
    numeric = {k: p for k, p in properties.items() if p.get("type") in ("number", "integer")}
    assert numeric, f"{model} has no numeric properties: {properties}"
    for key, prop in numeric.items():
        description = prop.get("description", "")
        assert re.search(r"\[[^\]]+\]", description), f"{model}.{key}: no [unit] in {description!r}"


def test_set_switches_the_observer_keeping_only_its_keys(paper_open_loop_path: Path) -> None:
    """--set observer.kind names another kind: the paper's gains go, cutoff_hz comes; the
    paper's initial keys stay in the spec and are one note, not an error."""
    loaded = load_spec(
        paper_open_loop_path, ["observer.kind=finite-difference", "observer.cutoff_hz=20"]
    )
    assert loaded.spec.observer.model_dump() == {
        "kind": "finite-difference",
        "cutoff_hz": 20.0,
        "initial_estimate": None,  # its own start: the first measurement
    }
    assert loaded.notes == (
        "initial.v_I, initial.omega_I, initial.theta_hat, initial.r_v: not used by the "
        "finite-difference observer",
    )
    back = load_spec(
        paper_open_loop_path,
        ["observer.kind=finite-difference", "observer.cutoff_hz=20",
         "observer.kind=immersion-invariance", "observer.a1=7", "observer.a3=9",
         "observer.lambda5=4"],
    )  # fmt: skip
    assert back.spec.observer == load_spec(paper_open_loop_path).spec.observer
    assert back.notes == ()


def test_a_patch_naming_the_default_kind_merges(paper_open_loop_path: Path, tmp_path: Path):
    """The shipped observer names no kind: a patch that names the paper's kind is the same
    kind, and merges."""
    spec = tmp_path / "s.yaml"
    spec.write_text(
        f"extends: {paper_open_loop_path}\nobserver: {{kind: immersion-invariance, a1: 5}}\n",
        encoding="utf-8",
    )
    observer = load_spec(spec).spec.observer
    assert (observer.kind, observer.a1, observer.a3) == ("immersion-invariance", 5.0, 9.0)


def test_set_switches_the_controller_keeping_its_target(paper_closed_loop_path: Path) -> None:
    """output-feedback and state-feedback share their keys: switching keeps them."""
    spec = load_spec(paper_closed_loop_path, ["controller.kind=state-feedback"]).spec
    assert spec.controller.kind == "state-feedback"
    assert spec.controller.target.x == 4.0


def test_a_shipped_name_loads_as_on_the_command_line(tmp_path, monkeypatch) -> None:
    """``load_spec("paper_open_loop.yaml")`` from any folder is the shipped spec; a file of
    that name in the folder comes first."""
    monkeypatch.chdir(tmp_path)
    assert load_spec("paper_open_loop.yaml").path == EXAMPLES / "paper_open_loop.yaml"
    mine = tmp_path / "paper_open_loop.yaml"
    mine.write_text((EXAMPLES / "paper_open_loop.yaml").read_text().replace("seed: 1", "seed: 5"))
    assert load_spec("paper_open_loop.yaml").spec.seed == 5
