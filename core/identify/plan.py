"""``diffobs identify`` end to end: read the log as ``estimate`` does, identify, write
FIT.yaml whole (via a temporary file, renamed) and, if asked, the report."""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..errors import InputFileError, SpecError
from ..estimate.inputs import inputs_on_clock
from ..estimate.recorded import Sources, read_recording
from ..runs.frame import write_whole
from ..sim.timing import timing
from ..spec.examples import examples_dir
from ..spec.load import LoadedSpec
from .identify import FIXABLE, Geometry, Identification, identify
from .log import GridLog, log_of
from .text import fit_yaml

POSITIVE = ("robot.mass", "robot.inertia", "friction.alpha1", "friction.alpha2")


@dataclass(frozen=True)
class IdentifyPlan:
    loaded: LoadedSpec
    recording: Path
    log: GridLog
    geometry: Geometry
    fixed: dict[str, float]
    warnings: list[str]
    notes: list[str]


def parse_fixes(items: Sequence[str]) -> dict[str, float]:
    """``["friction.alpha1=120"]`` → ``{"friction.alpha1": 120.0}``; bad input: exit 2."""
    fixed = {}
    for item in items:
        key, sep, raw = item.partition("=")
        key = key.strip()
        where = f"--fix {item}"
        if not sep or key not in FIXABLE:
            accepted = ", ".join(FIXABLE)
            raise SpecError(where, None, f"expected KEY=VALUE with KEY one of {accepted}")
        try:
            value = float(raw)
        except ValueError:
            raise SpecError(where, key, f"{raw!r} is not a number") from None
        if not math.isfinite(value) or (key in POSITIVE and value <= 0):
            need = "a positive number" if key in POSITIVE else "a finite number"
            raise SpecError(where, key, f"{raw!r}: expected {need}")
        fixed[key] = value
    return fixed


def plan_identify(
    loaded: LoadedSpec, recording: str | Path, sources: Sources, fixes: Sequence[str] = ()
) -> IdentifyPlan:
    """Read ``recording``'s pose and torques (any log ``estimate`` reads) onto the spec's log
    grid; the spec's wheel radius and half axle are the only robot values taken."""
    fixed = parse_fixes(fixes)
    spec = loaded.spec
    read = replace(sources, truth="none", wheel_speeds=None, gyro=None, twist=None)
    with read_recording(recording, read, frozenset({"pose", "torques"}), "identify") as got:
        pass
    inputs = inputs_on_clock(
        str(got.path), spec, got.pose, got.effort, None, timing(spec).tick_ns, {}
    )
    log = log_of(inputs)
    if len(log.pose) < 50:
        raise InputFileError(
            str(recording),
            f"{len(log.pose)} pose samples where the pose and the torques overlap: too few to "
            "identify 13 parameters (a log of tens of seconds is needed, docs/identify.md)",
        )
    _check_excited(str(recording), log)
    r = loaded.spec.robot
    geometry = Geometry(float(r.wheel_radius), float(r.half_axle))
    return IdentifyPlan(loaded, Path(recording), log, geometry, fixed, got.warnings(), got.notes)


def _check_excited(path: str, log: GridLog) -> None:
    """Refuse a log with nothing to identify from: torques that are zero throughout, or a
    pose that moves no more than its noise."""
    if not np.abs(log.u).max() > 0:
        raise InputFileError(path, "the torques are zero throughout: nothing drives the robot")
    moved = np.ptp(log.pose, axis=0) > 6.0 * log.sigma
    if not moved.any():
        raise InputFileError(
            path, "the pose moves no more than its noise (x, y and θ): nothing to identify from"
        )


def extends_path(spec_path: Path, out: Path) -> str:
    """How FIT.yaml at ``out`` names the spec: a shipped spec by its name, else its path
    relative to FIT.yaml's folder (``extends`` resolves both)."""
    spec_path = spec_path.resolve()
    if spec_path.parent == examples_dir().resolve():
        return spec_path.name
    return Path(os.path.relpath(spec_path, out.resolve().parent)).as_posix()


def run_identify(
    plan: IdentifyPlan, out: Path | None, progress: Callable[[str], None] = lambda stage: None
) -> Identification:
    """Identify, then write FIT.yaml to ``out`` (if given) whole or not at all."""
    result = identify(plan.log, plan.geometry, plan.fixed, progress)
    if out is not None:
        text = fit_yaml(result, extends_path(plan.loaded.path, out), plan.recording.name)
        write_whole(out, text)
    return result
