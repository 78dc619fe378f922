# Proposition 1 without noise: the velocity errors converge exponentially, and dropping the
# Coulomb term from the observer leaves a visibly larger error while the robot moves.
# Section IV-A's scenario with n(t) = 0 (a noise-free run is the paper's continuous system).
# Chosen here: the 5 s and 1e-6 of the convergence claim, the [1, 3] s window in which the
# robot still moves (|v| up to 0.32 m/s), and "visibly larger" as bounds 10× apart: max |v̄|
# over [1, 3] s ≤ 1e-3 m/s with the Coulomb term, ≥ 1e-2 m/s without (measured: 2.6e-4
# and 1.5e-2 m/s).
extends: paper_open_loop.yaml
name: paper-noise-free
description: Section IV-A without noise; the paper's observer and its no-Coulomb ablation.
noise: {kind: none}
variants:
  no-coulomb: {observer: {coulomb: false}}
checks:
  - {name: "v̄ ≤ 1e-6 by 5 s", signal: observer_error.v_bar, after: 5.0, max_abs: 1.0e-6, variants: [base]}
  - {name: "ω̄ ≤ 1e-6 by 5 s", signal: observer_error.omega_bar, after: 5.0, max_abs: 1.0e-6, variants: [base]}
  # docs/design.md §Slips: the globally guaranteed rate of eq. 17 is a1 + fω1 = 7 + 0.13.
  - {name: "ω̄ decays at ≥ a1 + fω1", signal: observer_error.omega_bar, after: 0.0, before: 2.0, rate_at_least: 7.13, variants: [base]}
  - {name: "r_v stays bounded by r_v(0)", signal: observer_estimate.r_v, bounded: 3.0}
  - {name: "r_v returns to 1", signal: observer_error.r_v_bar, final_below: 1.0e-6, variants: [base]}
  - {name: "v̄ small while moving (paper)", signal: observer_error.v_bar, after: 1.0, before: 3.0, max_abs: 1.0e-3, variants: [base]}
  - {name: "v̄ 10× larger without Coulomb", signal: observer_error.v_bar, after: 1.0, before: 3.0, max_abs_at_least: 1.0e-2, variants: [no-coulomb]}
