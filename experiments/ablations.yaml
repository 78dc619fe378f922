# The paper's observer beside its ablations and a baseline, all on the same noise n(t)
# (every run of one spec shares the seed): section IV-A's scenario with the paper's noise.
# Chosen here: the ±50 % friction beliefs (Assumption 1 violated), and the finite-difference
# baseline's 20 Hz cut-off (what a practitioner might pick for 1 kHz position data).
extends: paper_open_loop.yaml
name: ablations
description: The paper's observer, its ablations and a finite-difference baseline, same noise.
variants:
  no-coulomb: {observer: {coulomb: false}}
  no-scaling: {observer: {dynamic_scaling: false}}
  friction-plus-50:
    observer: {friction: {fv1: 0.225, fv2: 0.21, alpha1: 120, fw1: 0.195, fw2: 0.225, alpha2: 110}}
  friction-minus-50:
    observer: {friction: {fv1: 0.075, fv2: 0.07, alpha1: 120, fw1: 0.065, fw2: 0.075, alpha2: 110}}
  no-friction-model:
    observer: {friction: {fv1: 0, fv2: 0, alpha1: 120, fw1: 0, fw2: 0, alpha2: 110}}
  # from the paper's observer's own start, v̂(0) = 2.77 m/s, ω̂(0) = 4 rad/s (its noise-free
  # value at the paper's initial values): both estimators begin from the same error
  finite-difference:
    observer: {kind: finite-difference, cutoff_hz: 20, initial_estimate: {v: 2.77, omega: 4.0}}  # chosen
checks:  # the paper's claim holds for the paper's observer; the others are for comparison
  - {name: "v̄ stays near zero under noise", signal: observer_error.v_bar, after: 2.0, max_abs: 0.5, variants: [base]}
  - {name: "ω̄ stays near zero under noise", signal: observer_error.omega_bar, after: 2.0, max_abs: 0.5, variants: [base]}
