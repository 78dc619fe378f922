"""The table of checked claims over many runs (``diffobs checks``, ``make reproduce-paper``).

Each row: the run, the claim, the measured value, the bound with the comparator its check's
kind holds it to (``≤ 1e-07``, ``≥ 2.9``; ``docs/readme_claims.py`` reads the measured value
as the token before it), and the result. Columns are padded by display width: a label's
combining marks (v̄, x̃) take no column, an East Asian wide character two.
"""

from __future__ import annotations

import json
import re
import unicodedata
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from diffobs.core import InputFileError, listed_runs

from ..read.runfile import RunFile, open_run

# What each check kind holds the measured value to (core/runs/checks.py: value ≤ bound for
# the bounds, value ≥ bound for the *_at_least kinds and the decay rate).
COMPARATORS = {
    "max_abs": "≤",
    "max_abs_at_least": "≥",
    "rate_at_least": "≥",
    "bounded": "≤",
    "final_below": "≤",
    "rms_below": "≤",
    "rms_at_least": "≥",
    "mean_below": "≤",
    "mean_at_least": "≥",
    "late_rms_below": "≤",  # a trade-off study's (core/runs/tradeoff.py)
    "spearman_at_least": "≥",
    "late_rms_at_least": "≥",
}
# A summary without the check's kind: its detail ends "… = value R bound", R the relation
# that held (≤, ≥) or failed (>, <).
RELATION = re.compile(r" ([≤≥<>]) [-+0-9.]")
HOLDS = {"≤": "≤", ">": "≤", "≥": "≥", "<": "≥"}


@dataclass(frozen=True)
class ClaimRow:
    run: str  # spec name / file
    name: str
    detail: str
    value: float | None
    threshold: float | None  # None: not finite in the summary, or no bound (the run's status)
    passed: bool
    comparator: str = ""  # ≤ or ≥, as the check's kind holds value to threshold

    @property
    def bound(self) -> str:
        """The bound with its comparator: ``≤ 1e-07``, ``≥ 2.9``; ``—`` without one."""
        return "—" if self.threshold is None else f"{self.comparator} {self.threshold:g}"


def comparator(check: dict) -> str:
    """≤ or ≥ for a summary's check: from its ``kind``, else from its detail's relation."""
    kind = check.get("kind")
    if kind in COMPARATORS:
        return COMPARATORS[kind]
    found = RELATION.findall(str(check.get("detail", "")))
    return HOLDS[found[-1]] if found else ""


def display_width(text: str) -> int:
    """Terminal columns of ``text``: combining marks and format characters none, East Asian
    wide and fullwidth characters two, others one."""
    width = 0
    for c in text:
        if unicodedata.combining(c) or unicodedata.category(c) in ("Mn", "Me", "Cf"):
            continue
        width += 2 if unicodedata.east_asian_width(c) in ("W", "F") else 1
    return width


def pad(text: str, width: int, right: bool = False) -> str:
    """``text`` padded with spaces to ``width`` display columns (on the left if ``right``)."""
    fill = " " * max(width - display_width(text), 0)
    return fill + text if right else text + fill


def run_files(paths: Iterable[Path]) -> list[Path]:
    """MCAP files named, or in named folders: an experiment's folder gives the files its
    index lists (never a stray file beside them); any other folder its own MCAP files and
    those of its subfolders, by the same rule. A trade-off study's file is not a run."""
    out: list[Path] = []
    for path in map(Path, paths):
        if path.is_dir():
            out += _folder_runs(path)
        elif path.exists():
            if path.name != STUDY:
                out.append(path)
        else:
            raise InputFileError(str(path), "no such file or folder")
    return out


STUDY = "tradeoff.json"  # a trade-off study's file, whose checks are claims too


def study_files(paths: Iterable[Path]) -> list[Path]:
    """The trade-off studies named, or in named folders and their subfolders."""
    out: list[Path] = []
    for path in map(Path, paths):
        if path.is_dir():
            out += sorted(p for p in path.rglob(STUDY) if p.is_file())
        elif path.name == STUDY:
            out.append(path)
    return out


def study_rows(studies: Iterable[Path]) -> list[ClaimRow]:
    """The checks of each trade-off study, as rows (its folder's name as the run)."""
    rows = []
    for path in studies:
        try:
            checks = json.loads(path.read_text("utf-8"))["checks"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise InputFileError(str(path), f"not a trade-off study's file ({exc})") from None
        rows += [check_row(path.parent.name, check) for check in checks]
    return rows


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
                    None,
                    False,
                )
            )
        rows += [check_row(label, check) for check in run.summary.get("checks", [])]
    return rows


def check_row(label: str, check: dict) -> ClaimRow:
    """A check as a run's summary (or a study's file) records it, as a row of ``label``."""
    return ClaimRow(
        label,
        check["name"],
        check["detail"],
        check["value"],
        check["threshold"],
        check["passed"],
        comparator(check),
    )


def claims_table(rows: list[ClaimRow]) -> str:
    values = ["—" if r.value is None else f"{r.value:.4g}" for r in rows]
    width_run = max([display_width(r.run) for r in rows] + [3])
    width_name = max([display_width(r.name) for r in rows] + [5])
    width_value = max([display_width(v) for v in values] + [len("measured")])
    width_bound = max([display_width(r.bound) for r in rows] + [len("bound")])
    header = ("run", "claim", "measured", "bound")
    lines = [
        f"{pad(header[0], width_run)}  {pad(header[1], width_name)}  "
        f"{pad(header[2], width_value, True)}  {pad(header[3], width_bound, True)}  result"
    ]
    for r, value in zip(rows, values, strict=True):
        lines.append(
            f"{pad(r.run, width_run)}  {pad(r.name, width_name)}  {pad(value, width_value, True)}"
            f"  {pad(r.bound, width_bound, True)}  {'pass' if r.passed else 'FAIL'}"
        )
    failed = [r for r in rows if not r.passed]
    lines.append(f"{len(rows)} claims: {len(rows) - len(failed)} passed, {len(failed)} failed")
    for r in failed:
        lines.append(f"FAILED {r.run}: {r.name}: {r.detail}")
    return "\n".join(lines)


def load_claims(paths: Iterable[Path]) -> list[ClaimRow]:
    paths = list(paths)
    return claim_rows(open_run(p) for p in run_files(paths)) + study_rows(study_files(paths))
