# The paper's observer beside the estimators practitioners run
# (docs/design.md §Kalman filters): the EKF on the paper's model, the kinematic EKF
# (robot_localization's model), the finite-difference baseline and, from simulated wheel
# encoders and a gyro, wheel odometry and the kinematic EKF fusing them, on the paper's open loop,
# each at its shipped setting (the paper's gains; the filters' default q; finite differences
# at 5 Hz, chosen) and under one condition a variant: the paper's noise (one n(t) on x, y
# and θ), the same noise drawn independently on each, no noise, a wrong friction belief, the
# paper's large initial errors, and the filters' process noise swept. Every run of the file
# sees the same noise draws (one seed).
#
# Every estimator starts from the same error, v̂(0) − v(0) = ω̂(0) − ω(0) = 0.5 (chosen, as
# experiments/tradeoff.yaml), and a filter's prior is told it (initial_std of v and ω 0.5, of
# the pose the noise's 0.01). These are single settings: which estimator is better is a
# trade-off between speed and noise, which tradeoff.yaml measures; the checks below state
# what each run shows, not a win or a loss.
extends: paper_open_loop.yaml
name: estimators
description: The paper's observer, an EKF on its model, the kinematic EKF, finite differences and, from encoders and a gyro, wheel odometry and a fused EKF, each at its shipped setting.
observer:
  initial_estimate: {v: 0.5, omega: 0.5}                                   # chosen
# The robot's proprioceptive sensors, for the estimators that use them (docs/design.md
# §Simulated sensors): 4096 counts a wheel turn (a 1024-line quadrature encoder) read at
# 100 Hz, and a gyro of σ = 0.005 rad/s at 200 Hz without bias (all chosen). They change no
# other draw: the runs that do not use them see what they saw without them.
sensors:
  wheel_encoders: {counts_per_rev: 4096, rate_hz: 100}                     # chosen
  gyro: {std: 0.005, bias: 0.0, rate_hz: 200}                              # chosen
variants:
  # --- the paper's noise: one n(t) on x, y and θ (the base runs the paper's observer)
  ekf:
    observer: {kind: ekf, initial_std: {x: 0.01, y: 0.01, theta: 0.01, v: 0.5, omega: 0.5}}
  kinematic-ekf:
    observer: {kind: kinematic-ekf, initial_std: {x: 0.01, y: 0.01, theta: 0.01, v: 0.5, omega: 0.5}}
  finite-difference: {observer: {kind: finite-difference, cutoff_hz: 5}}   # chosen
  # --- the same noise, drawn independently on x, y and θ
  ii-independent: {noise: {shared: false}}
  ekf-independent:
    observer: {kind: ekf, initial_std: {x: 0.01, y: 0.01, theta: 0.01, v: 0.5, omega: 0.5}}
    noise: {shared: false}
  kinematic-ekf-independent:
    observer: {kind: kinematic-ekf, initial_std: {x: 0.01, y: 0.01, theta: 0.01, v: 0.5, omega: 0.5}}
    noise: {shared: false}
  finite-difference-independent:
    observer: {kind: finite-difference, cutoff_hz: 5}                      # chosen
    noise: {shared: false}
  # --- no noise (the filters still need an R: one of a millimetre, chosen)
  ii-noise-free: {noise: {kind: none}}
  ekf-noise-free:
    observer:
      kind: ekf
      measurement_noise: {x: 0.001, y: 0.001, theta: 0.001}
      initial_std: {x: 0.001, y: 0.001, theta: 0.001, v: 0.5, omega: 0.5}
    noise: {kind: none}
  kinematic-ekf-noise-free:
    observer:
      kind: kinematic-ekf
      measurement_noise: {x: 0.001, y: 0.001, theta: 0.001}
      initial_std: {x: 0.001, y: 0.001, theta: 0.001, v: 0.5, omega: 0.5}
    noise: {kind: none}
  finite-difference-noise-free:
    observer: {kind: finite-difference, cutoff_hz: 5}
    noise: {kind: none}
  # --- a friction belief 50 % off, independent noise
  ii-friction-minus-50:
    observer: {friction: {fv1: 0.075, fv2: 0.07, alpha1: 120, fw1: 0.065, fw2: 0.075, alpha2: 110}}
    noise: {shared: false}
  ii-friction-plus-50:
    observer: {friction: {fv1: 0.225, fv2: 0.21, alpha1: 120, fw1: 0.195, fw2: 0.225, alpha2: 110}}
    noise: {shared: false}
  ekf-friction-minus-50:
    observer:
      kind: ekf
      friction: {fv1: 0.075, fv2: 0.07, alpha1: 120, fw1: 0.065, fw2: 0.075, alpha2: 110}
      initial_std: {x: 0.01, y: 0.01, theta: 0.01, v: 0.5, omega: 0.5}
    noise: {shared: false}
  ekf-friction-plus-50:
    observer:
      kind: ekf
      friction: {fv1: 0.225, fv2: 0.21, alpha1: 120, fw1: 0.195, fw2: 0.225, alpha2: 110}
      initial_std: {x: 0.01, y: 0.01, theta: 0.01, v: 0.5, omega: 0.5}
    noise: {shared: false}
  # --- the paper's large initial errors (v̂(0) = 2.77 m/s, ω̂(0) = 4 rad/s, the paper's
  # observer's own start) for every estimator, without noise, the filters told them
  ii-noise-free-large-initial:
    observer: {initial_estimate: {v: 2.77, omega: 4.0}}
    noise: {kind: none}
  ekf-noise-free-large-initial:
    observer:
      kind: ekf
      initial_estimate: {v: 2.77, omega: 4.0}
      measurement_noise: {x: 0.001, y: 0.001, theta: 0.001}
      initial_std: {x: 0.001, y: 0.001, theta: 0.001, v: 2.77, omega: 4.0}
    noise: {kind: none}
  kinematic-ekf-noise-free-large-initial:
    observer:
      kind: kinematic-ekf
      initial_estimate: {v: 2.77, omega: 4.0}
      measurement_noise: {x: 0.001, y: 0.001, theta: 0.001}
      initial_std: {x: 0.001, y: 0.001, theta: 0.001, v: 2.77, omega: 4.0}
    noise: {kind: none}
  # --- what a robot without torque sensing has: wheel odometry (v̂, ω̂ from the encoders'
  # speeds), and the kinematic EKF fusing the pose, the encoders and the gyro; the speeds'
  # σ is the quantisation's, (2π/4096)/(0.01 s·√6) = 0.063 rad/s; independent noise
  wheel-odometry-independent:
    observer: {kind: wheel-odometry}
    noise: {shared: false}
  kinematic-ekf-encoders-gyro:
    observer:
      kind: kinematic-ekf
      initial_std: {x: 0.01, y: 0.01, theta: 0.01, v: 0.5, omega: 0.5}
      measurements: {pose: true, wheel_speeds: {std: 0.063}, gyro: {std: auto}}
    noise: {shared: false}
  # --- the filters' tuning: q_v = q_ω from 1e-4 to 100 [m²/s³, rad²/s³], independent noise
  # (tradeoff.yaml sweeps it wider, with the settling time beside the noise)
  ekf-q-1e-4:
    observer: {kind: ekf, process_noise: {v: 1.0e-4, omega: 1.0e-4}, initial_std: {x: 0.01, y: 0.01, theta: 0.01, v: 0.5, omega: 0.5}}
    noise: {shared: false}
  ekf-q-1:
    observer: {kind: ekf, process_noise: {v: 1, omega: 1}, initial_std: {x: 0.01, y: 0.01, theta: 0.01, v: 0.5, omega: 0.5}}
    noise: {shared: false}
  ekf-q-100:
    observer: {kind: ekf, process_noise: {v: 100, omega: 100}, initial_std: {x: 0.01, y: 0.01, theta: 0.01, v: 0.5, omega: 0.5}}
    noise: {shared: false}
  kinematic-ekf-q-1e-4:
    observer: {kind: kinematic-ekf, process_noise: {v: 1.0e-4, omega: 1.0e-4}, initial_std: {x: 0.01, y: 0.01, theta: 0.01, v: 0.5, omega: 0.5}}
    noise: {shared: false}
  kinematic-ekf-q-1:
    observer: {kind: kinematic-ekf, process_noise: {v: 1, omega: 1}, initial_std: {x: 0.01, y: 0.01, theta: 0.01, v: 0.5, omega: 0.5}}
    noise: {shared: false}
  kinematic-ekf-q-100:
    observer: {kind: kinematic-ekf, process_noise: {v: 100, omega: 100}, initial_std: {x: 0.01, y: 0.01, theta: 0.01, v: 0.5, omega: 0.5}}
    noise: {shared: false}
# What each run shows, each bound chosen from the measured value (in parentheses) with room;
# the late window is the run's second half, [10, 20] s. The NIS's band is its mean's 95 %
# band over the window's 10001 samples, for the measurement's degrees of freedom: three with
# independent noise, one with the shared noise (R has rank one).
checks:
  # --- the paper's noise (one n(t) on x, y and θ)
  - {name: "the paper's observer at its gains passes the noise through: late RMS of v̄ ≥ 0.05 (0.090)", signal: observer_error.v_bar, after: 10, rms_at_least: 0.05, variants: [base]}
  - {name: "the EKF, which knows the noise is shared, cancels it: ≤ 1e-6 (4.2e-8)", signal: observer_error.v_bar, after: 10, rms_below: 1.0e-6, variants: [ekf]}
  - {name: "so does the kinematic EKF: ≤ 1e-4 (1.7e-5)", signal: observer_error.v_bar, after: 10, rms_below: 1.0e-4, variants: [kinematic-ekf]}
  - {name: "finite differences at 5 Hz pass more of it: ≥ 0.2 (0.32)", signal: observer_error.v_bar, after: 10, rms_at_least: 0.2, variants: [finite-difference]}
  - {name: "the EKF's NIS, one degree of freedom: mean ≤ 1.028, its band's top", signal: observer_estimate.nis, after: 10, mean_below: 1.028, variants: [ekf]}
  - {name: "… and ≥ 0.972, its band's bottom", signal: observer_estimate.nis, after: 10, mean_at_least: 0.972, variants: [ekf]}
  # --- the same noise drawn independently on x, y and θ
  - {name: "independent noise, the paper's observer at its gains: late RMS of v̄ ≥ 0.05 (0.089)", signal: observer_error.v_bar, after: 10, rms_at_least: 0.05, variants: [ii-independent]}
  - {name: "independent noise, the EKF at its default q: ≤ 0.01 (0.0050)", signal: observer_error.v_bar, after: 10, rms_below: 0.01, variants: [ekf-independent]}
  - {name: "independent noise, the kinematic EKF at its default q: ≤ 0.03 (0.015)", signal: observer_error.v_bar, after: 10, rms_below: 0.03, variants: [kinematic-ekf-independent]}
  - {name: "independent noise, finite differences at 5 Hz: ≥ 0.2 (0.31)", signal: observer_error.v_bar, after: 10, rms_at_least: 0.2, variants: [finite-difference-independent]}
  - {name: "the EKF's NIS, three degrees of freedom: mean ≥ 2.9, just below its band [2.952, 3.048]", signal: observer_estimate.nis, after: 10, mean_at_least: 2.9, variants: [ekf-independent]}
  - {name: "… and ≤ 2.952, its band's bottom", signal: observer_estimate.nis, after: 10, mean_below: 2.952, variants: [ekf-independent]}
  - {name: "the EKF is conservative: mean NEES (two degrees of freedom, expected 2) ≤ 1", signal: observer_error.nees, after: 10, mean_below: 1.0, variants: [ekf-independent]}
  # --- no noise
  - {name: "noise-free, the paper's observer converges exponentially: late RMS of v̄ ≤ 1e-12 (1.4e-17)", signal: observer_error.v_bar, after: 10, rms_below: 1.0e-12, variants: [ii-noise-free]}
  - {name: "noise-free, the kinematic EKF keeps a lag under acceleration: ≥ 1e-7 (1.4e-6)", signal: observer_error.v_bar, after: 10, rms_at_least: 1.0e-7, variants: [kinematic-ekf-noise-free]}
  - {name: "noise-free, the EKF converges from the large initial errors: ≤ 1e-9 (1.8e-13)", signal: observer_error.v_bar, after: 10, rms_below: 1.0e-9, variants: [ekf-noise-free-large-initial]}
  - {name: "… and so does the paper's observer: ≤ 1e-12 (1.4e-17)", signal: observer_error.v_bar, after: 10, rms_below: 1.0e-12, variants: [ii-noise-free-large-initial]}
  # --- no torques: the encoders and the gyro
  - {name: "wheel odometry, from the encoders alone: late RMS of v̄ ≤ 0.005 (0.0016)", signal: observer_error.v_bar, after: 10, rms_below: 0.005, variants: [wheel-odometry-independent]}
  - {name: "the kinematic EKF fusing pose, encoders and gyro: late RMS of v̄ ≤ 0.005 (0.0014), a tenth of its pose alone", signal: observer_error.v_bar, after: 10, rms_below: 0.005, variants: [kinematic-ekf-encoders-gyro]}
  - {name: "… and of ω̄ ≤ 0.008 (0.0037), where the pose alone leaves 0.015", signal: observer_error.omega_bar, after: 10, rms_below: 0.008, variants: [kinematic-ekf-encoders-gyro]}
  # --- a wrong friction belief, the tuning
  - {name: "friction belief −50 %, the EKF at its default q: late RMS of v̄ ≥ 0.0075 (0.0099), twice its 0.0050", signal: observer_error.v_bar, after: 10, rms_at_least: 0.0075, variants: [ekf-friction-minus-50]}
  - {name: "friction belief −50 %, the paper's observer at its gains: ≤ 0.1 (0.089), as with the friction known", signal: observer_error.v_bar, after: 10, rms_below: 0.1, variants: [ii-friction-minus-50]}
  - {name: "q = 1e-4: the EKF's late RMS of v̄ ≤ 2e-4 (8.8e-5)", signal: observer_error.v_bar, after: 10, rms_below: 2.0e-4, variants: [ekf-q-1e-4]}
  - {name: "q = 100: the EKF passes the noise through: ≥ 0.2 (0.44)", signal: observer_error.v_bar, after: 10, rms_at_least: 0.2, variants: [ekf-q-100]}
