"""The table of checked claims over many runs (``diffobs checks``, ``make reproduce-paper``)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from diffobs.core import InputFileError, listed_runs

from .runfile import RunFile, open_run


@dataclass(frozen=True)
class ClaimRow:
    run: str  # spec name / file
    name: str
    detail: str
    value: float | None
    threshold: float
    passed: bool


def run_files(paths: Iterable[Path]) -> list[Path]:
    """MCAP files named, or in named folders: an experiment's folder gives the files its
    index lists (never a stray file beside them); any other folder its own MCAP files and
    those of its subfolders, by the same rule."""
    out: list[Path] = []
    for path in map(Path, paths):
        if path.is_dir():
            out += _folder_runs(path)
        elif path.exists():
            out.append(path)
        else:
            raise InputFileError(str(path), "no such file or folder")
    return out


def _folder_runs(folder: Path) -> list[Path]:
    listed = listed_runs(folder)
    if listed is not None:
        return listed
    out = sorted(p for p in folder.glob("*.mcap") if p.is_file())
    for sub in sorted(p for p in folder.iterdir() if p.is_dir()):
        out += _folder_runs(sub)
    return out


def claim_rows(runs: Iterable[RunFile]) -> list[ClaimRow]:
    rows = []
    for run in runs:
        label = f"{run.name}/{run.path.stem}" if run.path.stem != run.name else run.name
        status = run.summary.get("status", "unknown")
        if run.summary.get("kind") != "monte-carlo" and status != "ok":
            rows.append(
                ClaimRow(
                    label,
                    "run completes",
                    f"status {status} at t = {run.summary.get('t_end', 0):g} s",
                    None,
                    0.0,
                    False,
                )
            )
        for check in run.summary.get("checks", []):
            rows.append(
                ClaimRow(
                    label,
                    check["name"],
                    check["detail"],
                    check["value"],
                    check["threshold"],
                    check["passed"],
                )
            )
    return rows


def claims_table(rows: list[ClaimRow]) -> str:
    width_run = max([len(r.run) for r in rows] + [3])
    width_name = max([len(r.name) for r in rows] + [5])
    lines = [f"{'run':{width_run}}  {'claim':{width_name}}  {'measured':>11}  {'bound':>9}  result"]
    for r in rows:
        value = "—" if r.value is None else f"{r.value:.4g}"
        lines.append(
            f"{r.run:{width_run}}  {r.name:{width_name}}  {value:>11}  "
            f"{r.threshold:>9.3g}  {'pass' if r.passed else 'FAIL'}"
        )
    failed = [r for r in rows if not r.passed]
    lines.append(f"{len(rows)} claims: {len(rows) - len(failed)} passed, {len(failed)} failed")
    for r in failed:
        lines.append(f"FAILED {r.run}: {r.name}: {r.detail}")
    return "\n".join(lines)


def load_claims(paths: Iterable[Path]) -> list[ClaimRow]:
    return claim_rows(open_run(p) for p in run_files(paths))
