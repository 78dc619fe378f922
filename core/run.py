"""One run of one spec, streamed to ``OUT.mcap.part`` and renamed to ``OUT.mcap`` when whole."""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from .errors import InputFileError
from .foxglove import (
    ERROR,
    INFO,
    LOG,
    TF,
    WARNING,
    PathsAndScene,
    TfEncoder,
    foxglove_channels,
    log_message,
)
from .mcap_out import ContractEncoder, RunWriter, contract_channel
from .metrics import RunningStats
from .provenance import created_ns, provenance, version
from .signals import CHANNELS, ERROR_SIGNALS, REGULATION_SIGNALS, TARGET_TOPICS
from .simulate import Simulation
from .spec_load import LoadedSpec
from .spec_model import Spec

Progress = Callable[[int, int], None]  # (ticks done, ticks in all)


@dataclass(frozen=True)
class RunResult:
    path: Path
    status: str  # ok | diverged | interrupted
    t_reached: float
    summary: dict

    @property
    def exit_code(self) -> int:
        return 0 if self.status == "ok" else 1


def has_target(spec: Spec) -> bool:
    return spec.controller.kind != "position-feedback"


def topics_of(spec: Spec) -> list[str]:
    """The contract channels a run of ``spec`` writes."""
    return [t for t in CHANNELS if has_target(spec) or t not in TARGET_TOPICS]


def run_spec(
    loaded: LoadedSpec,
    out: Path,
    *,
    progress: Progress | None = None,
    should_stop: Callable[[], bool] | None = None,
    command: list[str] | None = None,
) -> RunResult:
    """Simulate ``loaded.spec`` and write every signal to ``out`` (via ``out.part``)."""
    spec = loaded.spec
    out = Path(out)
    part = out.with_name(out.name + ".part")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        stream = open(part, "wb")  # noqa: SIM115 - closed below, kept open across the run
    except OSError as exc:
        raise InputFileError(str(out), f"cannot write here: {exc.strerror or exc}") from None
    created = created_ns()
    signals = ERROR_SIGNALS + (REGULATION_SIGNALS if has_target(spec) else ())
    stats = RunningStats(signals)
    sim = Simulation(spec, should_stop=should_stop or (lambda: False))
    tick_ns = sim.grid.tick_ns
    contract = [ContractEncoder(topic) for topic in topics_of(spec)]
    tf = TfEncoder()
    target = spec.controller.target.model_dump() if has_target(spec) else None
    scene = PathsAndScene(tick_ns, sim.grid.n_ticks, target)
    channels = [contract_channel(e.topic) for e in contract] + foxglove_channels(target is not None)
    with stream:
        writer = RunWriter(stream, channels, version("diffobs"))
        writer.add_attachment(loaded.path.name, "application/yaml", loaded.text.encode(), created)
        writer.add_metadata("diffobs.spec", spec_record(loaded))
        writer.add_metadata("diffobs.provenance", provenance(command, created))
        writer.write_message(LOG, 0, log_message(0, INFO, start_text(spec)))
        for first, rows in sim:
            times = [(first + i) * tick_ns for i in range(len(rows))]
            dense = [(e.topic, e.encode(rows)) for e in contract]
            tf_true, tf_est = tf.encode(times, rows)
            dense += [(TF, tf_true), (TF, tf_est)]
            writer.write_ticks(times, dense, scene.block(first, times, rows))
            stats.add(rows)
            if progress:
                progress(sim.ticks_done, sim.grid.n_ticks)
        summary = {
            "status": sim.status,
            "t_end": sim.t_reached,
            "duration": spec.duration,
            "ticks": sim.ticks_done,
            "metrics": stats.result(),
        }
        end_ns = max(sim.ticks_done - 1, 0) * tick_ns
        level = {"ok": INFO, "interrupted": WARNING}.get(sim.status, ERROR)
        writer.write_message(LOG, end_ns, log_message(end_ns, level, end_text(summary)))
        writer.add_metadata("diffobs.summary", summary_record(summary))
        writer.finish()
    os.replace(part, out)
    return RunResult(path=out, status=sim.status, t_reached=sim.t_reached, summary=summary)


def start_text(spec: Spec) -> str:
    return (
        f"run started: {spec.name}, {spec.duration:g} s, controller {spec.controller.kind}, "
        f"noise {spec.noise.kind}, seed {spec.seed}"
    )


def end_text(summary: dict) -> str:
    status, t_end = summary["status"], summary["t_end"]
    text = {"ok": "run finished", "interrupted": "run interrupted", "diverged": "run diverged"}
    parts = [f"{text.get(status, status)} at t = {t_end:g} s"]
    metrics = summary["metrics"]
    if metrics:
        parts.append(f"final |v̄| = {abs(metrics['v_bar']['final']):.3g} m/s")
        parts.append(f"|ω̄| = {abs(metrics['omega_bar']['final']):.3g} rad/s")
    return ", ".join(parts)


def spec_record(loaded: LoadedSpec) -> dict[str, str]:
    spec = loaded.spec
    return {
        "name": spec.name,
        "file": loaded.path.name,
        "overrides": json.dumps(list(loaded.overrides)),
        "json": json.dumps(spec.model_dump(mode="json"), sort_keys=True),
    }


def summary_record(summary: dict) -> dict[str, str]:
    return {
        "status": summary["status"],
        "t_end": repr(summary["t_end"]),
        "json": json.dumps(summary, sort_keys=True),
    }
