# experiments/tradeoff.yaml's study with the friction belief +50 % off (the plant's stays the
# paper's): the estimators with a friction model, the paper's observer and the EKF, over the
# same settings from the same start. The kinematic EKF and finite differences have no
# friction model: their frontiers are tradeoff.yaml's.
extends: tradeoff.yaml
name: tradeoff-friction-plus-50
description: The trade-off with the friction belief +50 % off the plant's.
observer:
  friction: {fv1: 0.225, fv2: 0.21, alpha1: 120, fw1: 0.195, fw2: 0.225, alpha2: 110}
tradeoff:
  only: [immersion-invariance, ekf]
  checks:
    - {name: "t_s ≤ 1 s, friction +50 %: the EKF's late RMS of v̄ ≤ 0.003 (0.0022)", estimator: ekf, settles_within: 1.0, late_rms_below: 0.003}
    - {name: "t_s ≤ 1 s, friction +50 %: the paper's observer's ≥ 0.1 (0.16)", estimator: immersion-invariance, settles_within: 1.0, late_rms_at_least: 0.1}
