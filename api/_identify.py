"""A robot's model identified from its log (:func:`identify`), as ``diffobs identify`` does."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import diffobs.core as core

from ._simulate import spec_path


@dataclass(frozen=True)
class Fit:
    """What :func:`identify` found: ``values`` and ``errors`` (one standard error, χ²ᵣ-scaled)
    by spec key (``robot.mass``, ``friction.alpha1``, …, ``initial.x``), α's 95 % profile
    ``intervals``, what was ``held`` (``--fix``) and what is ``not_identified`` with the
    reason; ``chi2_reduced``, the ``diagnostics`` lines and the ``warnings``. Its text is the
    table the command prints."""

    values: dict[str, float]
    errors: dict[str, float]
    intervals: dict[str, tuple[float | None, float | None]]
    held: dict[str, float]
    not_identified: dict[str, str]
    chi2_reduced: float
    diagnostics: list[str]
    warnings: list[str]
    table: str

    def __repr__(self) -> str:
        return self.table


def identify(
    recording: str | os.PathLike,
    spec: str | os.PathLike,
    *overrides: str,
    pose: str | None = None,
    effort: str | None = None,
    joints: tuple[str, str] | None = None,
    time: str = "header",
    fix: dict[str, float] | None = None,
    out: str | os.PathLike | None = None,
) -> Fit:
    """Identify the robot's input gains and friction from ``recording`` (any log ``diffobs
    estimate`` reads, with the same topic options) with the geometry and log rate of
    ``spec`` (a file or a shipped spec's name, patched by ``overrides`` as ``--set`` takes
    them); ``fix`` holds values, as ``--fix`` does. With ``out``, FIT.yaml is written there
    too. Bad input raises ``SpecError`` or ``InputFileError``, as the command exits 2."""
    loaded = core.load_spec(spec_path(spec), overrides, recording=True)
    sources = core.Sources(pose=pose, effort=effort, joints=joints, time=time)
    fixes = [f"{key}={value}" for key, value in (fix or {}).items()]  # as --fix reads them
    plan = core.plan_identify(loaded, recording, sources, fixes)
    result = core.run_identify(plan, None if out is None else Path(out))
    found = [v for v in result.values if v.status == "identified"]
    return Fit(
        values={v.key: v.value for v in found},
        errors={v.key: v.se for v in found},
        intervals={v.key: v.interval for v in found if v.interval is not None},
        held={v.key: v.value for v in result.values if v.status == "fixed"},
        not_identified={v.key: v.reason for v in result.values if v.status == "not identified"},
        chi2_reduced=result.chi2_reduced,
        diagnostics=core.identify_diagnostics(result),
        warnings=list(result.warnings),
        table=core.identify_table(result),
    )
