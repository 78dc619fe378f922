"""Independent reference solution for the diffobs system, for tests of the RK4 kernel.

Written from the paper's equations (1-12, 22, 29-30; docs/design.md) and the spec
format (docs/spec.md), independently of ``core/``: nothing here imports or copies it.
The run is noise-free, so the measurements equal the true state (z_m = z, theta_m = theta),
and it is integrated with ``scipy.integrate.solve_ivp(method="DOP853")`` at tight tolerance.

State order: x, y, theta, v, omega, v_I, omega_I, theta_hat, r_v.

``observer.kind: finite-difference`` (the baseline without an observer) is written from its
definition: each measurement m in {x, y, theta} passes a first-order low-pass
q' = w_c (m - q), w_c = 2 pi cutoff_hz, whose output w_c (m - q) estimates m'; then
v_hat = cos(theta) x' + sin(theta) y' and omega_hat = theta'. The filter states q_x, q_y,
q_theta take the v_I, omega_I, theta_hat places of the state, r_v is 1, and q starts at the
first measurement (the initial pose, noise-free).

``controller.kind: excitation`` is written from docs/design.md §Controllers: f0 = lo, u1 on
the odd harmonics k·f0 ≤ hi, u2 on k = 2, 6, 10, …, amplitudes rms·sqrt(2/n), phases
uniform on [0, 2 pi) from SeedSequence(seed).spawn(2)[1], u1's lines first.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

STATE_NAMES = ("x", "y", "theta", "v", "omega", "v_I", "omega_I", "theta_hat", "r_v")
FRICTION_KEYS = ("fv1", "fv2", "alpha1", "fw1", "fw2", "alpha2")


def _observer_friction(spec: dict) -> dict:
    """The observer's friction belief: the plant's when ``observer.friction == "plant"``."""
    belief = spec["observer"].get("friction", "plant")
    source = spec["friction"] if belief == "plant" else belief
    return {k: float(source[k]) for k in FRICTION_KEYS}


def excitation_lines(spec: dict) -> tuple[list, list]:
    """The excitation's lines as (frequency [Hz], amplitude, phase) triples, u1's and u2's."""
    c = spec["controller"]
    lo, hi = c["band_hz"]
    k1 = [k for k in range(1, int(hi / lo) + 2, 2) if k * lo <= hi * (1 + 1e-9)]
    k2 = [k for k in range(2, int(hi / lo) + 2, 4) if k * lo <= hi * (1 + 1e-9)]
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(spec["seed"]).spawn(2)[1]))
    phases = rng.uniform(0.0, 2.0 * np.pi, len(k1) + len(k2))
    a1 = c["rms"]["u1"] * np.sqrt(2.0 / len(k1))
    a2 = c["rms"]["u2"] * np.sqrt(2.0 / len(k2))
    u1 = [(k * lo, a1, phases[i]) for i, k in enumerate(k1)]
    u2 = [(k * lo, a2, phases[len(k1) + i]) for i, k in enumerate(k2)]
    return u1, u2


def _multisine(t, spec: dict):
    u1_lines, u2_lines = excitation_lines(spec)
    u1 = sum(a * np.sin(2.0 * np.pi * f * t + p) for f, a, p in u1_lines)
    u2 = sum(a * np.sin(2.0 * np.pi * f * t + p) for f, a, p in u2_lines)
    return u1, u2


def _control(t, x, y, th, v_fb, w_fb, spec: dict):
    """u1, u2 of the spec's controller (works on scalars and on numpy arrays).

    ``v_fb``, ``w_fb`` are the velocities fed to the law: v_hat, omega_hat for
    output-feedback (eq. 30), the true v, omega for state-feedback (eq. 29).
    """
    c = spec["controller"]
    if c["kind"] == "position-feedback":  # section IV-A
        u1 = -c["kx"] * (np.cos(th) * x + np.sin(th) * y)
        u2 = -c["kc"] * th
        return u1, u2
    if c["kind"] == "excitation":  # open loop
        return _multisine(t, spec)
    g, e, tgt = c["gains"], c["excitation"], c["target"]
    of = _observer_friction(spec)  # controller friction = observer's belief, full model
    comp = 1.0 if c["friction_compensation"] else 0.0
    zx, zy, th_t = x - tgt["x"], y - tgt["y"], th - tgt["theta"]
    f = e["amplitude"] * np.sin(e["omega"] * t + e["phase"])
    u1 = (
        -g["p_v"] * (np.cos(th) * zx + np.sin(th) * zy)
        - g["d_v"] * v_fb
        + comp * (of["fv1"] * v_fb + of["fv2"] * np.tanh(of["alpha1"] * v_fb))
    )
    u2 = (
        -g["p_omega"] * th_t
        - g["d_omega"] * w_fb
        + g["K_I"] * f * (-np.sin(th) * zx + np.cos(th) * zy)
        + comp * (of["fw1"] * w_fb + of["fw2"] * np.tanh(of["alpha2"] * w_fb))
    )
    return u1, u2


def _finite_difference(spec: dict) -> bool:
    return spec["observer"].get("kind", "immersion-invariance") == "finite-difference"


def _derivatives(s, spec: dict):
    """The low-pass derivative estimates (x', y', theta') of the finite-difference baseline."""
    w_c = 2.0 * np.pi * spec["observer"]["cutoff_hz"]
    x, y, th, _, _, q_x, q_y, q_th, _ = s
    return w_c * (x - q_x), w_c * (y - q_y), w_c * (th - q_th)


def _estimates(s, spec: dict):
    """v_hat, omega_hat from the state (rows of ``s`` in STATE_NAMES order)."""
    o = spec["observer"]
    x, y, th, _, _, v_I, w_I, th_hat, _ = s
    if _finite_difference(spec):
        dx, dy, dth = _derivatives(s, spec)
        return np.cos(th) * dx + np.sin(th) * dy, dth
    v_hat = v_I + o["a3"] * (x * np.cos(th_hat) + y * np.sin(th_hat))
    w_hat = w_I + o["a1"] * th
    return v_hat, w_hat


def _inputs(t, s, spec: dict):
    v, w = s[3], s[4]
    v_hat, w_hat = _estimates(s, spec)
    if spec["controller"]["kind"] == "state-feedback":
        v_fb, w_fb = v, w
    else:
        v_fb, w_fb = v_hat, w_hat
    return _control(t, s[0], s[1], s[2], v_fb, w_fb, spec)


def reference_rhs(t: float, s: np.ndarray, spec: dict) -> np.ndarray:
    """Time derivative of the 9-state system (docs/design.md §State), noise-free."""
    o, pf = spec["observer"], spec["friction"]
    of = _observer_friction(spec)
    x, y, th, v, w, v_I, w_I, th_hat, r_v = s
    u1, u2 = _inputs(t, s, spec)
    v_hat, w_hat = _estimates(s, spec)

    # plant (eqs. 1-3)
    dx, dy, dth = np.cos(th) * v, np.sin(th) * v, w
    dv = u1 - pf["fv1"] * v - pf["fv2"] * np.tanh(pf["alpha1"] * v)
    dw = u2 - pf["fw1"] * w - pf["fw2"] * np.tanh(pf["alpha2"] * w)

    if _finite_difference(spec):  # q' = w_c (m - q) for each measurement; r_v stays 1
        dq_x, dq_y, dq_th = _derivatives(s, spec)
        return np.array([dx, dy, dth, dv, dw, dq_x, dq_y, dq_th, 0.0], dtype=float)

    if not o["dynamic_scaling"]:
        r_v = 1.0
    a1, a3, lam5 = o["a1"], o["a3"], o["lambda5"]
    cb = 1.0 if o["coulomb"] else 0.0  # coulomb: false drops tanh terms, observer only

    # observer (Proposition 1), with z_m = (x, y), theta_m = theta
    th_bar = th_hat - th
    r_bar = r_v - 1.0
    k_a = lam5 + 0.5 + 2.0 * a3 * r_bar * r_v
    dth_hat = w_hat - k_a * th_bar
    phi_perp_z = -np.sin(th_hat) * x + np.cos(th_hat) * y
    phi_phi = np.cos(th_hat) * np.cos(th) + np.sin(th_hat) * np.sin(th)
    dv_I = (
        -a3 * phi_perp_z * dth_hat
        - a3 * phi_phi * v_hat
        + u1
        - of["fv1"] * v_hat
        - cb * of["fv2"] * np.tanh(of["alpha1"] * v_hat)
    )
    dw_I = -a1 * w_hat + u2 - of["fw1"] * w_hat - cb * of["fw2"] * np.tanh(of["alpha2"] * w_hat)
    dr_v = (-(a3 / 4.0) * r_bar + 2.0 * a3 * r_v * th_bar**2) if o["dynamic_scaling"] else 0.0
    return np.array([dx, dy, dth, dv, dw, dv_I, dw_I, dth_hat, dr_v], dtype=float)


def initial_state(spec: dict) -> np.ndarray:
    """Initial state vector; r_v starts at 1 when dynamic scaling is off.

    finite-difference: q = (x, y, theta) at t = 0 (the first, noise-free measurement), r_v = 1.
    """
    init = spec["initial"]
    if _finite_difference(spec):
        x, y, th = float(init["x"]), float(init["y"]), float(init["theta"])
        return np.array([x, y, th, float(init["v"]), float(init["omega"]), x, y, th, 1.0])
    s0 = np.array([float(init[k]) for k in STATE_NAMES])
    if not spec["observer"]["dynamic_scaling"]:
        s0[8] = 1.0
    return s0


def reference_outputs(spec: dict, sol_y: np.ndarray, t: np.ndarray) -> dict[str, np.ndarray]:
    """Every logged signal from a (9, N) state history ``sol_y`` at times ``t``."""
    s = np.asarray(sol_y, dtype=float)
    t = np.asarray(t, dtype=float)
    out = {name: s[i].copy() for i, name in enumerate(STATE_NAMES)}
    if _finite_difference(spec) or not spec["observer"]["dynamic_scaling"]:
        out["r_v"] = np.ones_like(t)
    v_hat, w_hat = _estimates(s, spec)
    u1, u2 = _inputs(t, s, spec)
    out["t"] = t.copy()
    out["v_hat"], out["omega_hat"] = v_hat, w_hat
    out["v_bar"] = v_hat - out["v"]
    out["omega_bar"] = w_hat - out["omega"]
    out["theta_bar"] = out["theta_hat"] - out["theta"]
    out["r_v_bar"] = out["r_v"] - 1.0
    out["z_v"] = out["v_bar"] / out["r_v"]
    pf = spec["friction"]
    out["H_z"] = 0.5 * (  # eq. 25, plant's alpha1, alpha2
        pf["alpha2"] * out["omega_bar"] ** 2
        + pf["alpha1"] * out["z_v"] ** 2
        + out["theta_bar"] ** 2
        + out["r_v_bar"] ** 2
    )
    out["u1"] = np.broadcast_to(u1, t.shape).astype(float)
    out["u2"] = np.broadcast_to(u2, t.shape).astype(float)
    rb = spec["robot"]
    r, R = rb["wheel_radius"], rb["half_axle"]
    B = np.array([[1.0, 1.0], [2.0 * R, -2.0 * R]]) / r
    Mu = np.vstack([rb["mass"] * out["u1"], rb["inertia"] * out["u2"]])
    tau = np.linalg.solve(B, Mu)  # tau = B^-1 M u
    out["tau1"], out["tau2"] = tau[0], tau[1]
    return out


# DOP853's error estimator cannot see the Coulomb terms' zero crossings when it takes long
# steps: tanh(α2·ω) with α2 = 110 switches within |ω| ≲ 0.02 rad/s, which the closed loop
# crosses in ~5 ms. Measured on paper_closed_loop (noise-free, against rtol 1e-13): with no
# cap, rtol 1e-10 leaves a 2.5e-6 error in ω; capped at 10 ms it is 3.3e-9.
MAX_STEP = 1e-2  # s


def reference_solution(
    spec: dict,
    t_eval: np.ndarray,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    max_step: float = MAX_STEP,
) -> dict[str, np.ndarray]:
    """Integrate the noise-free system with DOP853 and return every logged signal."""
    t_eval = np.asarray(t_eval, dtype=float)
    sol = solve_ivp(
        reference_rhs,
        (float(t_eval[0]), float(t_eval[-1])),
        initial_state(spec),
        method="DOP853",
        rtol=rtol,
        atol=atol,
        t_eval=t_eval,
        dense_output=False,
        max_step=max_step,
        args=(spec,),
    )
    if not sol.success:
        raise RuntimeError(f"reference solve_ivp failed: {sol.message}")
    return reference_outputs(spec, sol.y, sol.t)


def held_observer_rhs(s, z_m, th_m, u, spec: dict) -> np.ndarray:
    """The observer of Proposition 1 alone (eqs. 6-12, 22), its inputs z_m, θ_m and u held:
    the derivative of (v_I, omega_I, theta_hat, r_v)."""
    o = spec["observer"]
    of = _observer_friction(spec)
    v_I, w_I, th_hat, r_v = s
    if not o["dynamic_scaling"]:
        r_v = 1.0
    a1, a3, lam5 = o["a1"], o["a3"], o["lambda5"]
    cb = 1.0 if o["coulomb"] else 0.0
    x, y = z_m
    v_hat = v_I + a3 * (x * np.cos(th_hat) + y * np.sin(th_hat))
    w_hat = w_I + a1 * th_m
    th_bar, r_bar = th_hat - th_m, r_v - 1.0
    k_a = lam5 + 0.5 + 2.0 * a3 * r_bar * r_v
    dth_hat = w_hat - k_a * th_bar
    phi_perp_z = -np.sin(th_hat) * x + np.cos(th_hat) * y
    phi_phi = np.cos(th_hat) * np.cos(th_m) + np.sin(th_hat) * np.sin(th_m)
    f_v = of["fv1"] * v_hat + cb * of["fv2"] * np.tanh(of["alpha1"] * v_hat)
    f_w = of["fw1"] * w_hat + cb * of["fw2"] * np.tanh(of["alpha2"] * w_hat)
    dv_I = -a3 * phi_perp_z * dth_hat - a3 * phi_phi * v_hat + u[0] - f_v
    dw_I = -a1 * w_hat + u[1] - f_w
    dr_v = (-(a3 / 4.0) * r_bar + 2.0 * a3 * r_v * th_bar**2) if o["dynamic_scaling"] else 0.0
    return np.array([dv_I, dw_I, dth_hat, dr_v])


def held_observer_solution(spec: dict, pose_t, pose, input_t, inputs, t_out) -> np.ndarray:
    """(v_hat, omega_hat) at ``t_out`` [s] of the observer driven by samples held at their
    latest value (pose rows x, y, θ at ``pose_t``; input rows u1, u2 at ``input_t``), from
    the spec's initial observer state at t = 0 (both first samples at or before 0).

    Integrated with DOP853 at rtol 1e-12 between consecutive breakpoints (sample instants and
    output times), where the inputs are constant."""
    init = spec["initial"]
    s = np.array([init["v_I"], init["omega_I"], init["theta_hat"], init["r_v"]], dtype=float)
    if not spec["observer"]["dynamic_scaling"]:
        s[3] = 1.0
    breaks = np.union1d(np.union1d(pose_t, input_t), t_out)
    breaks = breaks[(breaks >= 0.0) & (breaks <= t_out[-1])]
    out, k = [], 0
    a1, a3 = spec["observer"]["a1"], spec["observer"]["a3"]
    for i, t0 in enumerate(breaks):
        ip = np.searchsorted(pose_t, t0, side="right") - 1
        iu = np.searchsorted(input_t, t0, side="right") - 1
        (x, y, th), u = pose[ip], inputs[iu]
        while k < len(t_out) and t_out[k] == t0:
            v_hat = s[0] + a3 * (x * np.cos(s[2]) + y * np.sin(s[2]))
            out.append((v_hat, s[1] + a1 * th))
            k += 1
        if i + 1 < len(breaks):
            sol = solve_ivp(
                lambda t, q, z=(x, y), th=th, u=u: held_observer_rhs(q, z, th, u, spec),
                (t0, breaks[i + 1]), s, method="DOP853", rtol=1e-12, atol=1e-13,
            )  # fmt: skip
            s = sol.y[:, -1]
    return np.array(out)
