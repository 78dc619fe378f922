# Section IV-B of the paper: regulation to a point with the output feedback of eq. (30),
# the observer's v̂, ω̂ in the loop; Figs. 3-7.
#
# Taken from the paper (section IV): robot, friction, observer gains a1, a3, λ5, the initial
# pose z(0) = (0.1, 0.2), θ(0) = 0.5, the target z_d = (4, 3), θ_d = -π/6.
# Chosen here (the paper gives none of them), marked `# chosen` below: the gains p_v, d_v,
# p_ω, d_ω, K_I, the excitation f(t), the observer's initial values (those of section IV-A),
# the noise (none: the paper shows the closed loop without it), the duration, step and rate.
# The gains, f(t) and duration come from a grid search: they keep ‖z̃‖ below 2 % of ‖z̃(0)‖
# and |θ̃| below 0.05 rad over the last 5 s for output- and state-feedback, with and without
# 0.01 noise, and still do with each gain ±10 % or the phase ±0.2 rad, at peak |τ| ≈ 4 N·m
# (with K_I = 0 the robot stops about 1 m short, so the excitation really does the regulating).
name: paper-closed-loop
description: Section IV-B, regulation with the observer in the loop (Figs. 3-7).
duration: 30.0                                   # chosen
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
  friction: plant
controller:
  kind: output-feedback
  target: {x: 4, y: 3, theta: -pi/6}
  gains: {p_v: 3, d_v: 2, p_omega: 1.25, d_omega: 0.5, K_I: 2}        # chosen
  excitation: {kind: sin, amplitude: 1, omega: 2.25, phase: 9*pi/8}   # chosen
  friction_compensation: true
noise: {kind: none}                              # chosen
initial: {x: 0.1, y: 0.2, theta: 0.5, v: 0, omega: 0,
          v_I: 0.5, omega_I: 0.5, theta_hat: 0.6, r_v: 3}                 # observer values chosen
checks:  # section IV-B's claims: the closed loop regulates and the estimates converge
  # ‖z̃(T)‖ ≤ 0.05·‖z̃(0)‖ = 0.24 m holds when each of x̃, ỹ is within 0.17 m (chosen bound)
  - {name: "x̃ regulated", signal: regulation_error.x_err, final_below: 0.17}
  - {name: "ỹ regulated", signal: regulation_error.y_err, final_below: 0.17}
  - {name: "θ̃ regulated", signal: regulation_error.theta_err, final_below: 0.15}
  - {name: "v̄ ≤ 1e-6 by 5 s (closed loop)", signal: observer_error.v_bar, after: 5.0, max_abs: 1.0e-6}
  - {name: "ω̄ ≤ 1e-6 by 5 s (closed loop)", signal: observer_error.omega_bar, after: 5.0, max_abs: 1.0e-6}
  - {name: "r_v stays bounded by r_v(0)", signal: observer_estimate.r_v, bounded: 3.0}
  - {name: "r_v returns to 1", signal: observer_error.r_v_bar, final_below: 1.0e-6}
