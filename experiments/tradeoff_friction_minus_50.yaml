# experiments/tradeoff.yaml's study with the friction belief −50 % off (the plant's stays the
# paper's): the estimators with a friction model, the paper's observer and the EKF, over the
# same settings from the same start. The kinematic EKF and finite differences have no
# friction model: their frontiers are tradeoff.yaml's.
extends: tradeoff.yaml
name: tradeoff-friction-minus-50
description: The trade-off with the friction belief −50 % off the plant's.
observer:
  friction: {fv1: 0.075, fv2: 0.07, alpha1: 120, fw1: 0.065, fw2: 0.075, alpha2: 110}
tradeoff:
  only: [immersion-invariance, ekf]
  checks:
    - {name: "t_s ≤ 1 s, friction −50 %: the EKF's late RMS of v̄ ≤ 0.012 (0.0094)", estimator: ekf, settles_within: 1.0, late_rms_below: 0.012}
    - {name: "t_s ≤ 1 s, friction −50 %: the paper's observer's ≥ 0.1 (0.16)", estimator: immersion-invariance, settles_within: 1.0, late_rms_at_least: 0.1}
