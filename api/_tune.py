"""``diffobs.tune``: an estimator's settings from a recording, as ``diffobs tune`` finds them
(docs/python.md, docs/design.md §Tuning)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import diffobs.core as core

from ._simulate import spec_path


@dataclass(frozen=True)
class Tuned:
    """What :func:`tune` found: the tuned ``values`` and the spec's own (``before``) by spec
    key, the ``objective`` maximised or minimised and its ``score`` before and after (the
    log-likelihood, or the unit-free pose prediction score), the truth-free
    ``diagnostics`` of both passes (as ``Run.diagnostics``), the window scored from
    (``since`` [s]) and the table the command prints."""

    values: dict[str, float]
    before: dict[str, float]
    objective: str
    score: tuple[float, float]
    diagnostics: tuple[dict, dict]
    since: float
    table: str

    def __repr__(self) -> str:
        return self.table


def _scores(result) -> tuple[float, float]:
    """The objective before and after as it reads: ln L (which the search maximises), or
    the prediction score."""
    sign = -1.0 if result.objective == core.LIKELIHOOD else 1.0
    return sign * result.score_before, sign * result.score_after


def tune(
    recording: str | os.PathLike,
    spec: str | os.PathLike,
    *overrides: str,
    pose: str | None = None,
    effort: str | None = None,
    joints: tuple[str, str] | None = None,
    wheel_speeds: str | None = None,
    gyro: str | None = None,
    twist: str | None = None,
    time: str = "header",
    since: float | None = None,
    by: str | None = None,
    out: str | os.PathLike | None = None,
) -> Tuned:
    """Tune the observer of ``spec`` (a file or a shipped spec's name, patched by
    ``overrides`` as ``--set`` takes them) on ``recording`` with the topic options of
    ``diffobs estimate``; ``since``: score from this time on (default the log's second
    half); ``by``: ``"likelihood"`` or ``"prediction"``, as ``--by``. With ``out``,
    TUNED.yaml is written there too. Bad input raises ``SpecError`` or ``InputFileError``,
    as the command exits 2."""
    loaded = core.load_spec(spec_path(spec), overrides, recording=True)
    sources = core.Sources(pose=pose, effort=effort, joints=joints, time=time,
                           wheel_speeds=wheel_speeds, gyro=gyro, twist=twist)  # fmt: skip
    plan = core.plan_estimate(loaded, recording, sources, tune_r=True)
    result = core.run_tune(plan, since, by=by)
    if out is not None:
        core.write_tuned(result, plan, Path(out))
    keys = [(key, t) for t in result.values for key in t.knob.keys]
    return Tuned(
        values={key: t.after for key, t in keys},
        before={key: t.before for key, t in keys},
        objective=result.objective,
        score=_scores(result),
        diagnostics=(result.before, result.after),
        since=result.since,
        table=core.tune_table(result, plan.estimate_entry["recording"]),
    )
