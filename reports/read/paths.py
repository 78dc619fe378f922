"""Where a report goes by default."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path


def default_report_path(runs: Sequence[Path]) -> Path:
    """One run: ``RUN.html`` beside ``RUN.mcap``; several: ``A_vs_B….html`` beside the first."""
    first = Path(runs[0])
    if len(runs) == 1:
        return first.with_suffix(".html")
    stems = "_vs_".join(Path(r).stem for r in runs)
    if len(stems) > 120:
        stems = f"{first.stem}_vs_{len(runs) - 1}_more"
    return first.with_name(f"{stems}.html")
