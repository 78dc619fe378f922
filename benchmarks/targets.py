"""A target (a measured ratio against its limit, with the two measurements it came from) and
the table that prints a bench run's targets and machine."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class Side:
    """One side of a ratio: what was measured, its value and unit (``s``, ``µs/step``,
    ``MiB``)."""

    label: str
    value: float
    unit: str

    def __str__(self) -> str:
        return f"{self.label} {_number(self.value)} {self.unit}"


@dataclass(frozen=True)
class Target:
    """``measured`` / ``reference`` ≤ ``limit``; ``note`` says how the two were taken."""

    name: str
    limit: float
    measured: Side
    reference: Side
    note: str = ""

    @property
    def ratio(self) -> float:
        return self.measured.value / self.reference.value

    @property
    def met(self) -> bool:
        return self.ratio <= self.limit

    def as_dict(self) -> dict:
        return {**asdict(self), "ratio": self.ratio, "met": self.met}


@dataclass(frozen=True)
class Failure:
    """A target that could not be measured: the error that stopped its measurement."""

    name: str
    error: str
    limit: float | None = None

    def as_dict(self) -> dict:
        return {"name": self.name, "error": self.error, "limit": self.limit}


def _number(value: float) -> str:
    """Three significant digits, without an exponent for the magnitudes the bench shows."""
    if value == 0 or abs(value) >= 100:
        return f"{value:.0f}"
    return f"{value:.3g}" if abs(value) >= 0.001 else f"{value:.2e}"


def status(target: Target | Failure) -> str:
    if isinstance(target, Failure):
        return "FAILED"
    return "met" if target.met else "NOT MET"


def table(targets: Sequence[Target | Failure], machine: Sequence[str], header: str = "") -> str:
    """The targets one per row (name, ratio, limit, status, the two sides), then the machine
    lines, then the list of targets not met (or a line saying every target was met)."""
    head = ("target", "ratio", "limit", "status", "measured / reference")
    rows = []
    for t in targets:
        if isinstance(t, Failure):
            limit = "—" if t.limit is None else f"≤ {t.limit:g}×"
            rows.append((t.name, "—", limit, status(t), t.error))
        else:
            sides = f"{t.measured} / {t.reference}"
            rows.append((t.name, f"{t.ratio:.2f}×", f"≤ {t.limit:g}×", status(t), sides))
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(4)]

    def line(r: tuple[str, ...]) -> str:
        cells = [r[0].ljust(widths[0]), r[1].rjust(widths[1]), r[2].rjust(widths[2])]
        return "  ".join([*cells, r[3].ljust(widths[3]), r[4]]).rstrip()

    rule = "-" * (sum(widths) + 2 * 4 + len(head[4]))
    lines = [header] if header else []
    lines += [line(head), rule, *map(line, rows), rule]
    notes = [(t.name, t.note) for t in targets if isinstance(t, Target) and t.note]
    lines += [f"{name}: {note}" for name, note in notes]
    lines += ["", *machine, ""]
    missed = [t for t in targets if status(t) != "met"]
    if missed:
        lines.append("NOT MET:")
        for t in missed:
            why = t.error if isinstance(t, Failure) else f"{t.ratio:.2f}× > {t.limit:g}×"
            lines.append(f"  - {t.name}: {why}")
    else:
        lines.append(f"every target met ({len(targets)} of {len(targets)})")
    return "\n".join(lines)
