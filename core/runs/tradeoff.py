"""Run a trade-off study: every setting's noise-free twin and noisy runs, reduced to one row
(docs/design.md §Trade-off study; the plan is core/spec/tradeoff.py).

A row holds the twin's v̄(0), ω̄(0) and settling times t_s and the noisy runs' late RMS of v̄
and ω̄, their mean over the seeds and its standard error (core/runs/merit.py), and their
pose prediction error over the same window, which needs no truth
(:mod:`.prediction`); the study says how far the two rank each estimator's settings alike
(``rank_agreement``: Spearman's ρ). The runs are
held in memory, one at a time in each worker process, and only their figures are kept: the
study writes ``tradeoff.csv`` (one row a setting, the columns of :data:`COLUMNS`) and
``tradeoff.json`` (the rows, each setting's marks, the frontiers and the study's checks),
both whole or not at all.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import DiffobsError
from ..signals import COL
from ..spec.experiment import Experiment
from ..spec.tradeoff import FrontierCheck, RankCheck, Setting, TradeoffPlan
from .batch import map_in_pool, worker_stop, workers_for
from .folder_lock import folder_lock
from .frame import write_whole
from .in_memory import run_in_memory
from .merit import late_rms, settling_time
from .prediction import PosePrediction, pose_interval, position_rms
from .warm_up import warm_up

COLUMNS = (
    "estimator", "setting", "v_bar_0", "omega_bar_0", "t_s_v", "t_s_omega",
    "late_rms_v", "late_rms_v_se", "late_rms_omega", "late_rms_omega_se",
    "prediction_rms", "prediction_rms_se",
)  # fmt: skip
Progress = Callable[[int, int], None]  # (settings done, settings in all)


class TradeoffStopped(Exception):
    """The study was asked to stop before every setting had run."""


class RunFailed(DiffobsError):
    """A run of the study diverged: its settings have no figures (exit 1)."""

    exit_code = 1


@dataclass(frozen=True)
class TradeoffResult:
    folder: Path
    rows: list[dict]
    checks: list[dict]

    @property
    def failed(self) -> list[dict]:
        return [c for c in self.checks if not c["passed"]]

    @property
    def exit_code(self) -> int:
        return 1 if self.failed else 0


def setting_row(setting: Setting, window: tuple[float, float]) -> dict:
    """The twin's start and settling times, the noisy runs' late RMS over ``window`` (mean
    and standard error over the seeds); a run that does not complete is an error, a run
    stopped (:func:`~.batch.worker_stop`) raises :class:`TradeoffStopped`."""
    twin = _errors(setting.twin)
    row = {
        "estimator": setting.estimator,
        "setting": setting.setting,
        "v_bar_0": float(twin["v_bar"][0]),
        "omega_bar_0": float(twin["omega_bar"][0]),
        "t_s_v": settling_time(twin["t"], twin["v_bar"]),
        "t_s_omega": settling_time(twin["t"], twin["omega_bar"]),
    }
    rms = np.array(
        [
            [late_rms(e["t"], e["v_bar"], window), late_rms(e["t"], e["omega_bar"], window),
             e["prediction"]]
            for e in (_errors(loaded, window) for loaded in setting.noisy)
        ]
    )  # fmt: skip
    n = len(rms)
    mean, se = rms.mean(axis=0), rms.std(axis=0, ddof=1) / math.sqrt(n)
    row.update(
        late_rms_v=float(mean[0]), late_rms_v_se=float(se[0]),
        late_rms_omega=float(mean[1]), late_rms_omega_se=float(se[1]),
        prediction_rms=float(mean[2]), prediction_rms_se=float(se[2]),
    )  # fmt: skip
    return row


def _errors(loaded, window: tuple[float, float] | None = None) -> dict:
    """The run's t, v̄, ω̄ and, over ``window``, its pose prediction error at the ranking
    horizon [m] (:func:`~.prediction.position_rms`)."""
    run = run_in_memory(loaded, should_stop=worker_stop())
    status = run.summary["status"]
    if status == "interrupted":
        raise TradeoffStopped
    if status != "ok":
        raise RunFailed(
            f"{loaded.spec.observer.kind} run (seed {loaded.spec.seed}) {status} at "
            f"t = {run.summary['t_end']:g} s; the study needs every run whole"
        )
    c = run.columns
    errors = {"t": c[COL["t"]], "v_bar": c[COL["v_bar"]], "omega_bar": c[COL["omega_bar"]]}
    if window is not None:
        errors["prediction"] = window_prediction(loaded.spec, c.T, window)
    return errors


def window_prediction(spec, rows: np.ndarray, window: tuple[float, float]) -> float:
    """The pose prediction error at the ranking horizon from the starts in ``window``."""
    t = rows[:, COL["t"]]
    kept = rows[t <= window[1] + 1e-9]
    tick = 1.0 / spec.log.rate_hz
    prediction = PosePrediction(spec, tick, pose_interval(spec), len(kept), since=window[0])
    prediction.add(kept)
    value = position_rms(prediction.result())
    return math.nan if value is None else value


def _row_of(setting: Setting, window: tuple[float, float]) -> dict | None:
    try:
        return setting_row(setting, window)
    except TradeoffStopped:
        return None


def run_tradeoff(
    experiment: Experiment,
    out_dir: Path,
    *,
    workers: int | None = None,
    progress: Progress | None = None,
    should_stop: Callable[[], bool] = lambda: False,
    on_start: Callable[[], None] | None = None,
) -> TradeoffResult:
    """Run every setting of ``experiment.tradeoff`` over ``workers`` processes and write
    ``out_dir/<name>/tradeoff.csv`` and ``tradeoff.json``; raise :class:`TradeoffStopped` (nothing
    written) if ``should_stop()`` turned true first."""
    plan = experiment.tradeoff
    assert plan is not None  # a trade-off experiment's
    folder = Path(out_dir) / experiment.name
    with folder_lock(folder):
        if on_start:
            on_start()
        for spec in {s.estimator: s.twin.spec for s in plan.settings}.values():
            warm_up(spec)  # each estimator's kernel once, before the workers fork
        rows: list[dict | None] = [None] * len(plan.settings)
        done = 0

        def finished(i: int, row: dict | None) -> None:
            nonlocal done
            rows[i] = row
            done += 1
            if progress:
                progress(done, len(rows))

        workers = workers or workers_for(len(plan.settings))
        window = tuple(plan.study.late)
        map_in_pool(_row_of, [(s, window) for s in plan.settings], finished, workers, should_stop)
        if should_stop() or any(row is None for row in rows):
            raise TradeoffStopped
        found = [row for row in rows if row is not None]  # every row, as checked
        checks = [judge(check, found) for check in plan.study.checks]
        write_study(folder, plan, found, checks)
    return TradeoffResult(folder, found, checks)


def pareto_front(points: Sequence[tuple[float, float]]) -> list[int]:
    """The indices of the points no other point dominates (another is at most as large in
    both coordinates and smaller in one), in increasing first coordinate; points with a
    non-finite coordinate are never on it."""
    finite = [i for i, (a, b) in enumerate(points) if math.isfinite(a) and math.isfinite(b)]
    order = sorted(finite, key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def frontier_value(rows: Sequence[dict], estimator: str, signal: str, within: float) -> float:
    """The late RMS of ``estimator``'s quietest setting whose twin settles within ``within``
    seconds (its frontier, read as a step, at t_s = within); ∞ if none does."""
    key = "v" if signal == "v_bar" else "omega"
    values = [
        r[f"late_rms_{key}"]
        for r in rows
        if r["estimator"] == estimator and r[f"t_s_{key}"] <= within
    ]
    return min(values, default=math.inf)


def judge(check: FrontierCheck | RankCheck, rows: Sequence[dict]) -> dict:
    """One frontier or ranking claim, as a run's check is recorded (name, detail, value,
    threshold, passed, its comparator)."""
    if isinstance(check, RankCheck):
        return judge_rank(check, rows)
    value = frontier_value(rows, check.estimator, check.signal, check.settles_within)
    if check.late_rms_below is not None:
        threshold, kind, passed = (
            check.late_rms_below,
            "late_rms_below",
            value <= check.late_rms_below,
        )
        comparator = "≤"
    else:
        threshold, kind = check.late_rms_at_least, "late_rms_at_least"  # type: ignore[assignment]  # one is given
        passed, comparator = math.isfinite(value) and value >= threshold, "≥"
    what = f"late RMS of {check.signal} at t_s ≤ {check.settles_within:g} s"
    detail = (
        f"{what}: {value:.4g} {comparator} {threshold:g}"
        if math.isfinite(value)
        else f"no setting of {check.estimator} settles within {check.settles_within:g} s"
    )
    return {
        "name": check.name,
        "kind": kind,
        "detail": detail,
        "value": value if math.isfinite(value) else None,
        "threshold": threshold,
        "passed": bool(passed),
    }


def judge_rank(check: RankCheck, rows: Sequence[dict]) -> dict:
    """Spearman's ρ of the estimator's settings ranked by pose prediction and by late RMS."""
    mine = [r for r in rows if r["estimator"] == check.estimator]
    key = "v" if check.signal == "v_bar" else "omega"
    rho = rank_agreement(mine)[f"spearman_{key}"]
    passed = rho is not None and rho >= check.spearman_at_least
    shown = "undefined" if rho is None else f"{rho:.4g}"
    return {
        "name": check.name,
        "kind": "spearman_at_least",
        "detail": f"Spearman ρ of the pose prediction error and the late RMS of "
        f"{check.signal} over {len(mine)} settings: {shown} ≥ {check.spearman_at_least:g}",
        "value": rho,
        "threshold": check.spearman_at_least,
        "passed": bool(passed),
    }


def csv_text(rows: Sequence[dict]) -> str:
    """``tradeoff.csv``: :data:`COLUMNS`, numbers as Python's repr (∞ as ``inf``)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(COLUMNS)
    for row in rows:
        writer.writerow([repr(row[c]) if isinstance(row[c], float) else row[c] for c in COLUMNS])
    return out.getvalue()


def write_study(folder: Path, plan: TradeoffPlan, rows: list[dict], checks: list[dict]) -> None:
    marks = {i: list(s.marks) for i, s in enumerate(plan.settings) if s.marks}
    fronts: dict[str, dict] = {}
    for kind in dict.fromkeys(r["estimator"] for r in rows):
        index = [i for i, r in enumerate(rows) if r["estimator"] == kind]
        for key in ("v", "omega"):
            points = [(rows[i][f"t_s_{key}"], rows[i][f"late_rms_{key}"]) for i in index]
            fronts.setdefault(kind, {})[key] = [index[j] for j in pareto_front(points)]
    study = plan.study
    agreement = {kind: rank_agreement([r for r in rows if r["estimator"] == kind])
                 for kind in fronts}  # fmt: skip
    document = {
        "kind": "tradeoff",
        "name": plan.name,
        "start": {"v": study.start.v, "omega": study.start.omega},
        "seeds": study.seeds,
        "late": list(study.late),
        "noise": plan.settings[0].noisy[0].spec.noise.model_dump(),
        "rows": [{**row, "marks": marks.get(i, [])} for i, row in enumerate(rows)],
        "frontier": fronts,
        "rank_agreement": agreement,
        "checks": checks,
    }
    write_whole(folder / "tradeoff.csv", csv_text(rows))
    write_whole(
        folder / "tradeoff.json", json.dumps(_finite(document), indent=1, ensure_ascii=False)
    )


def rank_agreement(rows: Sequence[dict]) -> dict:
    """Spearman's ρ between one estimator's settings ranked by their pose prediction error
    and by their late RMS of v̄ and of ω̄ (None with fewer than three settings)."""
    from scipy.stats import spearmanr

    prediction = [r["prediction_rms"] for r in rows]
    out: dict = {"settings": len(rows)}
    for key in ("v", "omega"):
        late = [r[f"late_rms_{key}"] for r in rows]
        rho = spearmanr(prediction, late).statistic if len(rows) >= 3 else None
        out[f"spearman_{key}"] = None if rho is None or not math.isfinite(rho) else float(rho)
    return out


def _finite(value):
    """``value`` with every non-finite float as None (JSON has no ∞: a t_s of null never
    settles)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    return value
