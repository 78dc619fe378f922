"""The report's notes: values a spec marks as chosen, and the paper's known slips
(docs/design.md §Slips)."""

from __future__ import annotations

import re

PAPER_SLIPS = (
    "φ⊥ is not any vector orthogonal to φ: the cancellation in eq. (18) needs exactly "
    "dφ/dθ = (−sin θ, cos θ), which diffobs uses.",
    "tanh is monotone but not strongly monotone over all of ℝ, so the rate "
    "λ1 = a1 + fω1 + α2·fω2 of eq. (17) holds only near ω = 0; globally the guaranteed rate "
    "is a1 + fω1.",
    "The line that leads to eq. (14) drops the factor fω2 in front of tanh(α2·ω); "
    "eq. (14) itself carries it.",
    "The invariant set of eq. (22) is r_v ≥ 1, not r_v ≥ 0.",
    "Eq. (8) writes φ(θ) and z where the observer can only use the measured θ_m and z_m.",
)

_CHOSEN = re.compile(r"#.*\bchosen\b", re.I)


def chosen_values(source: str) -> list[str]:
    """Lines of the spec's source marked ``# chosen`` (a value the paper does not give)."""
    out = []
    for line in source.splitlines():
        if _CHOSEN.search(line) and not line.lstrip().startswith("#"):
            out.append(line.split("#", 1)[0].strip())
    return out
