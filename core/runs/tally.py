"""What a run's summary (``diffobs.summary``) is made of, fed its blocks of rows: the metrics
of its error signals and its checks (docs/design.md §Checks).

A check is judged when the file has its signal. One on a field the observer does not fill,
or on a channel the file does not have (an estimate's plant), is *not judged*: listed with
the reason, neither passed nor failed.
"""

from __future__ import annotations

import numpy as np

from ..sim.observers import observer_of
from ..sim.observers.continuous_discrete import pose_dof
from ..spec.model import Spec
from .channels import Layout, run_layout, summary_signals
from .checks import CheckEvaluator, CheckResult
from .innovations import InnovationTally
from .metrics import RunningStats
from .prediction import PosePrediction, pose_interval


class RunTally:
    """The metrics and checks of one run of ``spec`` (its ``variant``, which picks the
    checks), written as the channels of ``layout`` (by default a simulated run's);
    ``missing`` says why a channel the layout lacks is not there. ``label`` is the variant
    the summary names (an estimate's is ``estimate``); ``duration`` the run's (the spec's
    unless given), whose second half gives the metrics' ``late_rms``; ``interval`` the
    pose's sample interval [s] (a simulated run's unless given), for the diagnostics'
    pose prediction."""

    def __init__(
        self,
        spec: Spec,
        variant: str = "base",
        layout: Layout | None = None,
        *,
        label: str | None = None,
        missing: str = "the controller has no target",
        duration: float | None = None,
        interval: float | None = None,
    ) -> None:
        layout = layout or run_layout(spec)
        self.spec, self.variant, self.label = spec, variant, label or variant
        duration = spec.duration if duration is None else duration
        self._stats = RunningStats(summary_signals(layout), late_from=duration / 2)
        logged = {topic: {field for field, _ in fields} for topic, fields in layout.channels}
        kind = observer_of(spec).kind
        judged, self.not_judged = [], []
        for check in spec.checks:
            if check.variants is not None and variant not in check.variants:
                continue
            fields = logged.get(check.topic)
            if fields is not None and check.field in fields:
                judged.append(check.for_run(spec))
                continue
            if check.field in observer_of(spec).absent:
                reason = f"{check.signal} is not logged by the {kind} observer"
            else:
                reason = f"{check.topic} is not written: {missing}"
            self.not_judged.append({"name": check.label, "signal": check.signal, "reason": reason})
        self._evaluator = CheckEvaluator(tuple(judged), variant)
        tick = 1.0 / spec.log.rate_hz
        interval = pose_interval(spec) if interval is None else interval
        n_ticks = round(duration / tick) + 1
        self._prediction = PosePrediction(spec, tick, interval, n_ticks)
        self._innovations = (InnovationTally(pose_dof=pose_dof(spec))
                             if observer_of(spec).is_filter else None)  # fmt: skip

    def add(self, rows: np.ndarray, covered: np.ndarray | None = None) -> None:
        """A block of rows; ``covered``: those a truth covers, for the metrics and checks
        (the diagnostics need none)."""
        judged = rows if covered is None else rows[covered]
        self._stats.add(judged)
        self._evaluator.add(judged)
        self._prediction.add(rows)
        if self._innovations is not None:
            self._innovations.add(rows)

    def diagnostics(self) -> dict:
        """What can be judged without a truth (docs/design.md §Innovation tests, §Pose
        prediction): a filter's innovation tests, every estimator's pose prediction."""
        innovations = self._innovations.result() if self._innovations is not None else {}
        return {**innovations, "prediction_rms": self._prediction.result()}

    def of_simulation(self, sim) -> tuple[list[CheckResult], dict]:
        """:meth:`summary` of a simulated run, once ``sim`` (a ``Simulation``) ended."""
        return self.summary(sim.status, sim.t_reached, sim.ticks_done, sim.spec.duration)

    def summary(
        self, status: str, t_end: float, ticks: int, duration: float
    ) -> tuple[list[CheckResult], dict]:
        """The checks' results and the run's summary, once it ended with ``status`` at
        ``t_end`` [s] after ``ticks`` rows, of ``duration`` [s] planned."""
        results = self._evaluator.results(complete=status == "ok")
        return results, {
            "status": status,
            "variant": self.label,
            "t_end": t_end,
            "duration": duration,
            "ticks": ticks,
            "metrics": self._stats.result(),
            "checks": [r.as_dict() for r in results],
            "not_judged": list(self.not_judged),
            "diagnostics": self.diagnostics(),
        }
