# The paper's observer beside the estimators practitioners run
# (docs/design.md §Kalman filters): the EKF on the paper's model, the kinematic EKF
# (robot_localization's model) and
# the finite-difference baseline, on the paper's open loop. Each variant names its observer
# and its condition: the paper's noise (one n(t) on x, y and θ), the same noise drawn
# independently on each, no noise, a wrong friction belief, the paper's observer's large
# initial errors, and the EKF's process noise swept. Every run of the file sees the same
# noise draws (one seed).
extends: paper_open_loop.yaml
name: estimators
description: The paper's observer, an EKF on its model, the kinematic EKF and finite differences.
variants:
  # --- the paper's noise: one n(t) on x, y and θ (the base runs the paper's observer)
  ekf: {observer: {kind: ekf}}
  kinematic-ekf: {observer: {kind: kinematic-ekf}}
  finite-difference: {observer: {kind: finite-difference, cutoff_hz: 5}}   # chosen
  # --- the same noise, drawn independently on x, y and θ
  ii-independent: {noise: {shared: false}}
  ekf-independent: {observer: {kind: ekf}, noise: {shared: false}}
  kinematic-ekf-independent: {observer: {kind: kinematic-ekf}, noise: {shared: false}}
  finite-difference-independent:
    observer: {kind: finite-difference, cutoff_hz: 5}                      # chosen
    noise: {shared: false}
  # --- no noise (the filters still need an R: one of a millimetre, chosen)
  ii-noise-free: {noise: {kind: none}}
  ekf-noise-free:
    observer: {kind: ekf, measurement_noise: {x: 0.001, y: 0.001, theta: 0.001}}
    noise: {kind: none}
  kinematic-ekf-noise-free:
    observer: {kind: kinematic-ekf, measurement_noise: {x: 0.001, y: 0.001, theta: 0.001}}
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
    observer: {kind: ekf, friction: {fv1: 0.075, fv2: 0.07, alpha1: 120, fw1: 0.065, fw2: 0.075, alpha2: 110}}
    noise: {shared: false}
  ekf-friction-plus-50:
    observer: {kind: ekf, friction: {fv1: 0.225, fv2: 0.21, alpha1: 120, fw1: 0.195, fw2: 0.225, alpha2: 110}}
    noise: {shared: false}
  # --- the paper's observer's initial errors (v̂(0) = 2.77 m/s, ω̂(0) = 4 rad/s) for the
  # filters, independent noise
  ekf-large-initial:
    observer: {kind: ekf, initial_estimate: {v: 2.77, omega: 4.0}}
    noise: {shared: false}
  ekf-noise-free-large-initial:
    observer:
      kind: ekf
      initial_estimate: {v: 2.77, omega: 4.0}
      measurement_noise: {x: 0.001, y: 0.001, theta: 0.001}
    noise: {kind: none}
  kinematic-ekf-noise-free-large-initial:
    observer:
      kind: kinematic-ekf
      initial_estimate: {v: 2.77, omega: 4.0}
      measurement_noise: {x: 0.001, y: 0.001, theta: 0.001}
    noise: {kind: none}
  kinematic-ekf-large-initial:
    observer: {kind: kinematic-ekf, initial_estimate: {v: 2.77, omega: 4.0}}
    noise: {shared: false}
  # --- the EKF's tuning: q_v = q_ω from 1e-4 to 100 [m²/s³, rad²/s³], independent noise
  ekf-q-1e-4: {observer: {kind: ekf, process_noise: {v: 1.0e-4, omega: 1.0e-4}}, noise: {shared: false}}
  ekf-q-1: {observer: {kind: ekf, process_noise: {v: 1, omega: 1}}, noise: {shared: false}}
  ekf-q-100: {observer: {kind: ekf, process_noise: {v: 100, omega: 100}}, noise: {shared: false}}
  kinematic-ekf-q-1e-4: {observer: {kind: kinematic-ekf, process_noise: {v: 1.0e-4, omega: 1.0e-4}}, noise: {shared: false}}
  kinematic-ekf-q-1: {observer: {kind: kinematic-ekf, process_noise: {v: 1, omega: 1}}, noise: {shared: false}}
  kinematic-ekf-q-100: {observer: {kind: kinematic-ekf, process_noise: {v: 100, omega: 100}}, noise: {shared: false}}
# What the runs show, each bound chosen from the measured value (in parentheses) with room:
# the late window is the run's second half, [10, 20] s.
checks:
  # --- the paper's noise (one n(t) on x, y and θ)
  - {name: "the paper's observer passes the noise through (0.090)", signal: observer_error.v_bar, after: 10, rms_at_least: 0.05, variants: [base]}
  - {name: "the EKF, which knows the noise is shared, cancels it (4.6e-8)", signal: observer_error.v_bar, after: 10, rms_below: 1.0e-6, variants: [ekf]}
  - {name: "so does the kinematic EKF (1.7e-5)", signal: observer_error.v_bar, after: 10, rms_below: 1.0e-4, variants: [kinematic-ekf]}
  - {name: "finite differences at 5 Hz are noisier still (0.32)", signal: observer_error.v_bar, after: 10, rms_at_least: 0.2, variants: [finite-difference]}
  - {name: "its NIS has one degree of freedom: mean 1 (0.995)", signal: observer_estimate.nis, after: 10, mean_below: 1.05, variants: [ekf]}
  - {name: "… and not less (0.995)", signal: observer_estimate.nis, after: 10, mean_at_least: 0.95, variants: [ekf]}
  # --- the same noise drawn independently on x, y and θ
  - {name: "independent noise: the paper's observer (0.089)", signal: observer_error.v_bar, after: 10, rms_at_least: 0.05, variants: [ii-independent]}
  - {name: "independent noise: the EKF is 18× better (0.0050)", signal: observer_error.v_bar, after: 10, rms_below: 0.01, variants: [ekf-independent]}
  - {name: "independent noise: the kinematic EKF 6× (0.015)", signal: observer_error.v_bar, after: 10, rms_below: 0.03, variants: [kinematic-ekf-independent]}
  - {name: "independent noise: finite differences (0.31)", signal: observer_error.v_bar, after: 10, rms_at_least: 0.2, variants: [finite-difference-independent]}
  - {name: "the EKF's NIS: mean 3, at the lower edge of its 95 % band [2.952, 3.048] (2.95)", signal: observer_estimate.nis, after: 10, mean_at_least: 2.9, variants: [ekf-independent]}
  - {name: "… and below its top (2.95)", signal: observer_estimate.nis, after: 10, mean_below: 3.05, variants: [ekf-independent]}
  - {name: "the EKF is conservative: mean NEES below 2 with the model exact (0.14)", signal: observer_error.nees, after: 10, mean_below: 1.0, variants: [ekf-independent]}
  # --- no noise
  - {name: "noise-free, the paper's observer converges exponentially (1.4e-17)", signal: observer_error.v_bar, after: 10, rms_below: 1.0e-12, variants: [ii-noise-free]}
  - {name: "noise-free, the kinematic EKF keeps a lag under acceleration (1.4e-6)", signal: observer_error.v_bar, after: 10, rms_at_least: 1.0e-7, variants: [kinematic-ekf-noise-free]}
  - {name: "noise-free, the EKF converges from the large initial errors (7.6e-13)", signal: observer_error.v_bar, after: 10, rms_below: 1.0e-9, variants: [ekf-noise-free-large-initial]}
  # --- a wrong friction belief, the large initial errors, the tuning
  - {name: "friction belief −50 %: the EKF's error doubles (0.0099)", signal: observer_error.v_bar, after: 10, rms_at_least: 0.0075, variants: [ekf-friction-minus-50]}
  - {name: "friction belief −50 %: the paper's observer barely moves (0.089)", signal: observer_error.v_bar, after: 10, rms_below: 0.1, variants: [ii-friction-minus-50]}
  - {name: "from v̂(0) = 2.77 m/s the EKF settles as from 0 (0.0050)", signal: observer_error.v_bar, after: 10, rms_below: 0.01, variants: [ekf-large-initial]}
  - {name: "q = 1e-4: the EKF's error falls to 8.8e-5", signal: observer_error.v_bar, after: 10, rms_below: 2.0e-4, variants: [ekf-q-1e-4]}
  - {name: "q = 100: the EKF passes the noise through (0.44)", signal: observer_error.v_bar, after: 10, rms_at_least: 0.2, variants: [ekf-q-100]}
