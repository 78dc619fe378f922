# Identification data: the robot driven open loop, no feedback, by zero-mean random-phase
# multisines on u1 and u2 (docs/design.md §Controllers), with the paper's observer beside it.
#
# Taken from the paper (section IV): robot, friction, observer gains and the observer's
# initial conditions.
# Chosen here (the paper has no identification experiment), and marked `# chosen` below:
#   - the excitation: f0 = 0.05 Hz (period 20 s, three periods in the run), lines up to
#     1 Hz (u1 on the odd harmonics, 10 lines; u2 on k = 2, 6, 10, …, 5 lines), rms 0.3 m/s²
#     on u1 and 0.3 rad/s² on u2: v and ω sweep well beyond the Coulomb knees 3/α1 = 0.025
#     m/s and 3/α2 ≈ 0.027 rad/s in both directions, the path closes every period. With
#     seed 1's phases and 0.6 rad/s² on u2, ω crosses its knee too fast for `diffobs
#     identify` to find α2 (its profile is flat towards ∞); at 0.3 it finds α2 within 10 %;
#   - the noise: Gaussian, standard deviation 0.01 (1 cm, 0.01 rad), drawn at 1 kHz and held,
#     independent on x, y and θ (`shared: false`, as a real pose sensor's);
#   - the duration, the step and the log rate, the start at rest at the origin;
#   - the checks: the path stays within 2 m of the start on x and y (measured with seed 1:
#     |x| ≤ 0.93 m, |y| ≤ 0.23 m, at most 0.95 m from the start; v in ±0.36 m/s, ω in
#     ±0.34 rad/s; |v| > 0.025 m/s for 40 % of the samples each way, |ω| > 3/α2 for 34 %).
name: identify-excitation
description: Open-loop multisine excitation of u1 and u2 for identification, the observer beside it.
duration: 60.0                                   # chosen
seed: 1                                          # chosen
integrator: {method: rk4, dt: 1.0e-4}            # chosen
log: {rate_hz: 1000}                             # chosen
robot: {mass: 5.64, inertia: 3.115, wheel_radius: 0.09, half_axle: 0.157}
friction: {fv1: 0.15, fv2: 0.14, alpha1: 120, fw1: 0.13, fw2: 0.15, alpha2: 110}
observer:
  a1: 7
  a3: 9
  lambda5: 4                                     # the paper's "λ = 4"
  coulomb: true
  dynamic_scaling: true
  friction: plant                                # Assumption 1: the friction is known
controller: {kind: excitation, rms: {u1: 0.3, u2: 0.3}, band_hz: [0.05, 1.0]}  # chosen
noise: {kind: gaussian, std: 0.01, rate_hz: 1000, targets: [x, y, theta], shared: false}  # chosen
initial: {x: 0, y: 0, theta: 0, v: 0, omega: 0,                                # chosen
          v_I: 0.5, omega_I: 0.5, theta_hat: 0.6, r_v: 3}
checks:
  - {name: "x stays within 2 m of the start", signal: robot_state.x, bounded: 2.0}
  - {name: "y stays within 2 m of the start", signal: robot_state.y, bounded: 2.0}
