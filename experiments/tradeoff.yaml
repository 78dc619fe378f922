# Each estimator over its own settings, from the same start, as a speed–noise trade-off
# (docs/design.md §Trade-off study): for every setting a noise-free twin gives the settling
# times t_s of |v̄| and |ω̄| (to 2 % of their start), and 20 noisy runs (σ = 0.01 drawn
# independently on x, y and θ, the Monte Carlo's seeds: run i of every setting sees the same
# noise) give the late RMS of v̄ and ω̄ over [10, 20] s with its standard error.
#
# Every estimator starts from the same error, v̂(0) − v(0) = ω̂(0) − ω(0) = 0.5 (chosen); the
# filters' prior is told that error (initial_std of v and ω 0.5, of the pose the noise's σ),
# and their R is the noise's. Each estimator's knobs are swept wide enough to show its whole
# frontier: the paper's observer a1 = a3 (and λ5 at the paper's gains), the filters q_v = q_ω,
# finite differences their cut-off.
extends: paper_open_loop.yaml
name: tradeoff
description: Each estimator over its own tuning, from the same start - late RMS against settling time.
noise: {shared: false}
tradeoff:
  start: {v: 0.5, omega: 0.5}                    # chosen
  seeds: 20
  late: [10, 20]
  estimators:
    immersion-invariance:
      settings:
        - {observer.a1: 0.35, observer.a3: 0.35}
        - {observer.a1: 0.5, observer.a3: 0.5}
        - {observer.a1: 1, observer.a3: 1}
        - {observer.a1: 2, observer.a3: 2}
        - {observer.a1: 4, observer.a3: 4}
        - {observer.a1: 7, observer.a3: 9}
        - {observer.a1: 16, observer.a3: 16}
        - {observer.a1: 32, observer.a3: 32}
        - {observer.a1: 7, observer.a3: 9, observer.lambda5: 1}
        - {observer.a1: 7, observer.a3: 9, observer.lambda5: 16}
      marks:
        "paper's gains": {observer.a1: 7, observer.a3: 9}
    ekf:
      settings:
        - {observer.process_noise: {v: 1.0e-8, omega: 1.0e-8}}
        - {observer.process_noise: {v: 1.0e-6, omega: 1.0e-6}}
        - {observer.process_noise: {v: 1.0e-4, omega: 1.0e-4}}
        - {observer.process_noise: {v: 0.01, omega: 0.01}}
        - {observer.process_noise: {v: 1, omega: 1}}
        - {observer.process_noise: {v: 100, omega: 100}}
        - {observer.process_noise: {v: 10000, omega: 10000}}
      marks:
        shipped default: {observer.process_noise: {v: 0.01, omega: 0.01}}
    kinematic-ekf:
      settings:
        - {observer.process_noise: {v: 1.0e-8, omega: 1.0e-8}}
        - {observer.process_noise: {v: 1.0e-6, omega: 1.0e-6}}
        - {observer.process_noise: {v: 1.0e-4, omega: 1.0e-4}}
        - {observer.process_noise: {v: 0.01, omega: 0.01}}
        - {observer.process_noise: {v: 1, omega: 1}}
        - {observer.process_noise: {v: 100, omega: 100}}
        - {observer.process_noise: {v: 10000, omega: 10000}}
      marks:
        shipped default: {observer.process_noise: {v: 0.01, omega: 0.01}}
    finite-difference:
      settings:
        - {observer.cutoff_hz: 0.5}
        - {observer.cutoff_hz: 1}
        - {observer.cutoff_hz: 2}
        - {observer.cutoff_hz: 5}
        - {observer.cutoff_hz: 10}
        - {observer.cutoff_hz: 20}
        - {observer.cutoff_hz: 50}
      marks:
        "estimators.yaml's 5 Hz": {observer.cutoff_hz: 5}
  # Each estimator at matched settling time: the late RMS of v̄ of its quietest setting whose
  # noise-free twin settles within the time named (its frontier there), each bound chosen
  # from the measured value (in parentheses) with room.
  checks:
    - {name: "t_s ≤ 1 s, friction known: the EKF's late RMS of v̄ ≤ 1e-6 (9.4e-9)", estimator: ekf, settles_within: 1.0, late_rms_below: 1.0e-6}
    - {name: "t_s ≤ 1 s, friction known: the paper's observer's ≥ 0.03 (0.040)", estimator: immersion-invariance, settles_within: 1.0, late_rms_at_least: 0.03}
    - {name: "t_s ≤ 1 s: the kinematic EKF's ≥ 0.3 (0.45)", estimator: kinematic-ekf, settles_within: 1.0, late_rms_at_least: 0.3}
    - {name: "t_s ≤ 1 s: finite differences' ≥ 1 (1.3)", estimator: finite-difference, settles_within: 1.0, late_rms_at_least: 1.0}
    - {name: "t_s ≤ 5 s, friction known: the paper's observer's ≤ 0.005 (0.0035)", estimator: immersion-invariance, settles_within: 5.0, late_rms_below: 0.005}
    - {name: "t_s ≤ 5 s: the kinematic EKF's ≤ 0.1 (0.080)", estimator: kinematic-ekf, settles_within: 5.0, late_rms_below: 0.1}
    - {name: "t_s ≤ 5 s: finite differences' ≥ 0.3 (0.64)", estimator: finite-difference, settles_within: 5.0, late_rms_at_least: 0.3}
    # With no truth, the pose prediction error at 100·Δ ranks each estimator's settings as
    # their late RMS of v̄ does (Spearman's ρ; docs/design.md §Pose prediction).
    - {name: "no truth: the pose prediction ranks the paper's observer's settings as the truth does (ρ 1.00)", estimator: immersion-invariance, spearman_at_least: 0.9}
    - {name: "no truth: … the EKF's (ρ 1.00)", estimator: ekf, spearman_at_least: 0.9}
    - {name: "no truth: … the kinematic EKF's (ρ 0.96)", estimator: kinematic-ekf, spearman_at_least: 0.9}
    - {name: "no truth: … finite differences' (ρ 1.00)", estimator: finite-difference, spearman_at_least: 0.9}
