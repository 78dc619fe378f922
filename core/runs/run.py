"""One run of one spec, streamed to ``OUT.mcap.part`` and renamed to ``OUT.mcap`` when whole."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..record.foxglove import INFO
from ..sim.simulate import Simulation
from ..spec.load import LoadedSpec
from ..spec.model import Spec
from .channels import has_target, run_layout
from .frame import run_file
from .output import RunOutput, spec_record
from .tally import RunTally

Progress = Callable[[int, int], None]  # (ticks done, ticks in all)


@dataclass(frozen=True)
class RunResult:
    path: Path
    status: str  # ok | diverged | interrupted
    t_reached: float
    summary: dict

    @property
    def failed_checks(self) -> list[dict]:
        return [c for c in self.summary.get("checks", []) if not c["passed"]]

    @property
    def exit_code(self) -> int:
        return 0 if self.status == "ok" and not self.failed_checks else 1


def run_spec(
    loaded: LoadedSpec,
    out: Path,
    *,
    variant: str = "base",
    progress: Progress | None = None,
    should_stop: Callable[[], bool] | None = None,
    command: list[str] | None = None,
    on_start: Callable[[], None] | None = None,
    where: dict[str, str] | None = None,
) -> RunResult:
    """Simulate ``loaded.spec`` and write every signal to ``out`` (via ``out.part``).

    ``where`` goes into the file's provenance (a cluster's scheduler and worker)."""
    spec = loaded.spec
    layout = run_layout(spec)
    with run_file(out) as stream:
        tally = RunTally(spec, variant, layout)
        if on_start:
            on_start()
        sim = Simulation(spec, should_stop=should_stop or (lambda: False))
        record = RunOutput(
            stream,
            loaded,
            layout,
            tick_ns=sim.grid.tick_ns,
            n_ticks=sim.grid.n_ticks,
            spec_record=spec_record(loaded, variant),
            opening=[(INFO, run_start_text(spec, variant))],
            command=command,
            where=where,
            target=spec.controller.target.model_dump() if has_target(spec) else None,  # type: ignore[union-attr]  # has_target
        )
        for first, rows in sim:
            record.block(first, rows)
            tally.add(rows)
            if progress:
                progress(sim.ticks_done, sim.grid.n_ticks)
        results, summary = tally.of_simulation(sim)
        record.finish(results, summary)
    return RunResult(path=Path(out), status=sim.status, t_reached=sim.t_reached, summary=summary)


def run_start_text(spec: Spec, variant: str) -> str:
    return (
        f"run started: {spec.name} ({variant}), {spec.duration:g} s, controller "
        f"{spec.controller.kind}, observer {spec.observer.kind}, noise {spec.noise.kind}, "
        f"seed {spec.seed}"
    )
