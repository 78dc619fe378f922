"""The paper's known slips, which every report notes (docs/design.md §Slips); the values a
spec marks as chosen are :mod:`.chosen`'s."""

from __future__ import annotations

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
