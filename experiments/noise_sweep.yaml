# How the paper's observer and the finite-difference baseline degrade with the noise level:
# none, the level chosen for Fig. 1 (0.01) and five times it. Same seed, so the three levels
# are one realisation scaled.
extends: paper_open_loop.yaml
name: noise-sweep
description: Noise levels 0, 0.01 (Fig. 1) and 0.05 for the paper's observer and a baseline.
variants:
  # from the paper's observer's own start, v̂(0) = 2.77 m/s, ω̂(0) = 4 rad/s (its noise-free
  # value at the paper's initial values): both estimators begin from the same error
  finite-difference:
    observer: {kind: finite-difference, cutoff_hz: 20, initial_estimate: {v: 2.77, omega: 4.0}}  # chosen
sweep:
  noise.std: [0.0, 0.01, 0.05]
# The paper's observer's error grows with the noise in proportion (one realisation scaled): after
# 2 s max |v̄| is 36σ at both noisy levels, and 1.9e-8 m/s without noise, the floor `plus` allows.
checks:
  - {name: "v̄ bounded at 40× the noise", signal: observer_error.v_bar, after: 2.0, max_abs: 40, per: noise.std, plus: 1.0e-6, variants: [base]}
