"""An identification as people read it: the table and diagnostics printed, and FIT.yaml, the
spec patch whose every value carries its uncertainty in a comment on its line."""

from __future__ import annotations

import textwrap

from .identify import Identification, Value

FRICTION_NOTE = (
    "the observer believes `friction` when its `observer.friction` is `plant` (the shipped "
    "specs); a spec that gives the observer its own friction keeps it"
)


def _g(x: float | None, digits: int = 6) -> str:
    return "—" if x is None else f"{x:.{digits}g}"


def uncertainty(v: Value) -> str:
    """'± SE unit' and, for α, its 95 % profile interval; or why it has no number."""
    if v.status != "identified":
        return v.reason
    text = f"± {_g(v.se, 3)} {v.unit}"
    if v.interval is not None:
        lo, hi = v.interval
        text += f"; 95 % profile interval [{_g(lo, 4)}, {_g(hi, 4)}]"
    return text


def identify_rows(result: Identification) -> list[tuple[str, str, str, str]]:
    """(key, status, value as shown, its uncertainty or why it has none), table order."""
    rows = []
    for v in result.values:
        shown = _g(v.value) if v.status != "not identified" else "not identified"
        note = uncertainty(v) if v.status != "fixed" else "held (--fix)"
        rows.append((v.key, v.status, shown, note))
    return rows


def identify_table(result: Identification) -> str:
    """The values, then the diagnostics and warnings, as printed by ``diffobs identify``."""
    width = max(len(v.key) for v in result.values)
    lines = [f"{'parameter':<{width}}  {'value':>12}  uncertainty (1 SE, χ²ᵣ-scaled)"]
    for key, _, shown, note in identify_rows(result):
        lines.append(f"{key:<{width}}  {shown:>12}  {note}")
    for what, value, se in result.combinations:
        lines.append(f"{what:<{width}}  {_g(value):>12}  ± {_g(se, 3)} (what the log determines)")
    lines += ["", "diagnostics:"] + ["  " + line for line in identify_diagnostics(result)]
    lines += [f"warning: {warning}" for warning in result.warnings]
    return "\n".join(lines)


def identify_diagnostics(result: Identification) -> list[str]:
    """One line a channel, then the Jacobian's rank and condition, χ²ᵣ and the noise."""
    lines = []
    for d in result.diagnostics:
        lines.append(
            f"{d.name}: {d.reversals} reversals through ±{_g(d.zone, 3)} {d.unit} (3/α); "
            f"beyond +3/α {100 * d.beyond[0]:.1f} %, beyond −3/α {100 * d.beyond[1]:.1f} %; "
            f"speeds (5/50/95 %) {_g(d.quantiles[0], 3)}, {_g(d.quantiles[1], 3)}, "
            f"{_g(d.quantiles[2], 3)} {d.unit}"
        )
    sp, fit = result.spread, result.result
    sigma = result.log.sigma
    lines.append(
        f"Jacobian: rank {sp.rank} of {sp.columns}, condition {sp.condition:.3g}; "
        f"χ²ᵣ {fit.chi2_reduced:.4g} (N = {fit.residuals.size}, {sp.columns} free); "
        f"pose noise σ {sigma[0]:.3g} m, {sigma[1]:.3g} m, {sigma[2]:.3g} rad"
    )
    return lines


def fit_yaml(result: Identification, extends: str, source: str) -> str:
    """FIT.yaml: ``extends`` the spec identified with, and sets what the log determined."""
    by_key = {v.key: v for v in result.values}
    head = [
        f"# diffobs identify: the model of {source}",
        f"# Output error on {len(result.log.pose)} pose samples, χ²ᵣ {result.chi2_reduced:.4g}; "
        "each value's comment is its standard error",
        "# (χ²ᵣ-scaled) or α's 95 % profile interval. Apply it as a spec (diffobs estimate LOG",
        "# --spec FIT.yaml), extend it (extends: FIT.yaml) or pass the values with --set:",
    ]
    sets = [
        f"--set {k}={_g(v.value)}" for k, v in by_key.items()
        if v.status == "identified" and not k.startswith("initial.")
    ]  # fmt: skip
    head += [f"#   {' '.join(sets[i : i + 2])}" for i in range(0, len(sets), 2)]
    note = f"The friction: {FRICTION_NOTE}."
    head += textwrap.wrap(note, 90, initial_indent="# ", subsequent_indent="# ")
    body = [f"extends: {extends}"]
    for section in ("robot", "friction"):
        rows = [v for k, v in by_key.items() if k.startswith(section + ".") and v.value is not None]
        if not rows:
            continue
        body.append(f"{section}:")
        for v in rows:
            entry = f"  {v.key.split('.', 1)[1]}: {_g(v.value, 8)}"
            note = uncertainty(v) if v.status == "identified" else "held (--fix), not identified"
            body.append(f"{entry:<28}# {note}")
    missing = [v for v in by_key.values() if v.status == "not identified"]
    if missing:
        body.append("# not identified, left out (the base spec's values stand):")
        body += [f"#   {v.key}: {v.reason}" for v in missing]
    for what, value, se in result.combinations:
        body.append(f"#   determined instead: {what} = {_g(value)} ± {_g(se, 3)}")
    return "\n".join(head + body) + "\n"
