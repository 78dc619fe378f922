# Section IV-A of the paper: the observer runs beside a noisy position feedback and is not
# in the loop; Figs. 1 (the noise) and 2 (v̄, ω̄).
#
# Taken from the paper (section IV): robot, friction, observer gains, kx, kc and every
# initial condition.
# Chosen here (the paper does not give them), and marked `# chosen` below:
#   - the noise of Fig. 1: one zero-mean Gaussian signal n(t), standard deviation 0.01
#     (1 cm on x and y, 0.01 rad on θ), drawn at 1 kHz and held between draws, added to
#     x, y and θ alike (`shared: true`: the paper adds the same n(t) to z and θ);
#   - the duration (20 s: the errors have settled well before), the step and log rate;
#   - the bounds of the checks: "near zero" is 0.5 (m/s, rad/s) after 2 s, a fifth of the
#     initial errors (2.7 m/s, 4.0 rad/s); measured with seed 1: 0.36 and 0.29.
name: paper-open-loop
description: Section IV-A, the observer beside a noisy position feedback (Figs. 1-2).
duration: 20.0                                   # chosen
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
controller: {kind: position-feedback, kx: 4, kc: 3.75}
noise: {kind: gaussian, std: 0.01, rate_hz: 1000, targets: [x, y, theta], shared: true}  # chosen
initial: {x: 0.1, y: 0.3, theta: 0.5, v: 0, omega: 0,
          v_I: 0.5, omega_I: 0.5, theta_hat: 0.6, r_v: 3}
checks:  # section IV-A's claim for Fig. 2: with the noise, the errors stay near zero
  - {name: "v̄ stays near zero under noise", signal: observer_error.v_bar, after: 2.0, max_abs: 0.5}
  - {name: "ω̄ stays near zero under noise", signal: observer_error.omega_bar, after: 2.0, max_abs: 0.5}
  - {name: "r_v stays bounded by r_v(0)", signal: observer_estimate.r_v, bounded: 3.0}
  - {name: "r_v returns to 1", signal: observer_error.r_v_bar, after: 10.0, max_abs: 0.01}
