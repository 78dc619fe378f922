"""The small matrix algebra of the Kalman filters' corrections (:mod:`.continuous_discrete`,
:mod:`.measurements`): the state tuple as x̂ and P and back, products by loops, a 3×3
inverse, the positive semi-definite test and the angle wrap. Written out for numba: the
matrices are at most 5×5, and numba's BLAS would need SciPy.
"""

from __future__ import annotations

import math

import numpy as np

from ..numba_jit import jit

N_MEAN = 5
TWO_PI = 2.0 * math.pi


@jit
def unpack(o):
    """x̂ (5) and P (5×5) of the state tuple, as arrays."""
    x = np.empty(N_MEAN)
    for i in range(N_MEAN):
        x[i] = o[i]
    cov = np.empty((N_MEAN, N_MEAN))
    k = N_MEAN
    for i in range(N_MEAN):
        for j in range(i, N_MEAN):
            cov[i, j] = cov[j, i] = o[k]
            k += 1
    return x, cov


@jit
def pack(x, cov, tail):
    """The state tuple of x̂, P (its upper triangle of (P + Pᵀ)/2) and the tail of the
    latest correction (:func:`innovation_tail`)."""
    c = 0.5 * (cov + cov.T)
    return (
        x[0], x[1], x[2], x[3], x[4],
        c[0, 0], c[0, 1], c[0, 2], c[0, 3], c[0, 4], c[1, 1], c[1, 2], c[1, 3], c[1, 4],
        c[2, 2], c[2, 3], c[2, 4], c[3, 3], c[3, 4], c[4, 4],
    ) + tail  # fmt: skip


# The state tuple's tail, after x̂ and P: the pose's NIS (held, the ``nis`` field), then the
# latest correction of any kind: its code (0 the pose, else :data:`~.measurements.EVENT_CODE`),
# the number of corrections so far, its normalised innovation e = L⁻¹·ỹ (S = L·Lᵀ; zeros
# past its dimension), its NIS ỹᵀ·S⁻¹·ỹ and ln det S (docs/design.md §Innovation tests).
TAIL = ("nis", "innovation_kind", "corrections", "innovation_0", "innovation_1",
        "innovation_2", "innovation_nis", "innovation_log_det")  # fmt: skip
N_TAIL = len(TAIL)
TAIL_AT = N_MEAN + 15
ZERO_TAIL = (0.0,) * N_TAIL  # the tail's rates, and its start


@jit
def innovation_tail(o, code, innovation, s, nis, pose_nis):
    """The tail after a correction of ``code`` with innovation ỹ, its S and NIS;
    ``pose_nis`` the pose's NIS to hold (the previous one after another kind)."""
    e, log_det = whiten(s, innovation)
    return (
        pose_nis, float(code), o[TAIL_AT + 2] + 1.0, e[0], e[1], e[2], nis, log_det,
    )  # fmt: skip


@jit
def whiten(s, y):
    """e = L⁻¹·y (zeros past y's length 1–3) and ln det S, for S = L·Lᵀ positive definite
    (its Cholesky factor L, lower triangular)."""
    n = s.shape[0]
    low = np.zeros((n, n))
    e = np.zeros(3)
    log_det = 0.0
    for j in range(n):
        d = s[j, j]
        for k in range(j):
            d -= low[j, k] * low[j, k]
        low[j, j] = math.sqrt(d)
        log_det += 2.0 * math.log(low[j, j])
        for i in range(j + 1, n):
            v = s[i, j]
            for k in range(j):
                v -= low[i, k] * low[j, k]
            low[i, j] = v / low[j, j]
    for i in range(n):
        v = y[i]
        for k in range(i):
            v -= low[i, k] * e[k]
        e[i] = v / low[i, i]
    return e, log_det


@jit
def wrap(angle):
    """The angle on (−π, π]."""
    return angle - TWO_PI * math.ceil((angle - math.pi) / TWO_PI)


@jit
def inverse3(s):
    """S⁻¹ of a symmetric 3×3 S, and whether S is positive definite (its leading minors)."""
    m1 = s[0, 0]
    m2 = s[0, 0] * s[1, 1] - s[0, 1] * s[1, 0]
    c00 = s[1, 1] * s[2, 2] - s[1, 2] * s[2, 1]
    c01 = s[1, 2] * s[2, 0] - s[1, 0] * s[2, 2]
    c02 = s[1, 0] * s[2, 1] - s[1, 1] * s[2, 0]
    det = s[0, 0] * c00 + s[0, 1] * c01 + s[0, 2] * c02
    inv = np.empty((3, 3))
    ok = m1 > 0.0 and m2 > 0.0 and det > 0.0
    if not ok:
        return inv, False
    inv[0, 0], inv[1, 0], inv[2, 0] = c00 / det, c01 / det, c02 / det
    inv[0, 1] = (s[0, 2] * s[2, 1] - s[0, 1] * s[2, 2]) / det
    inv[1, 1] = (s[0, 0] * s[2, 2] - s[0, 2] * s[2, 0]) / det
    inv[2, 1] = (s[0, 1] * s[2, 0] - s[0, 0] * s[2, 1]) / det
    inv[0, 2] = (s[0, 1] * s[1, 2] - s[0, 2] * s[1, 1]) / det
    inv[1, 2] = (s[0, 2] * s[1, 0] - s[0, 0] * s[1, 2]) / det
    inv[2, 2] = m2 / det
    return inv, True


@jit
def mul(a, b):
    """a·b by loops: small matrices, and no BLAS (numba's would need SciPy)."""
    out = np.zeros((a.shape[0], b.shape[1]))
    for i in range(a.shape[0]):
        for k in range(a.shape[1]):
            aik = a[i, k]
            for j in range(b.shape[1]):
                out[i, j] += aik * b[k, j]
    return out


@jit
def positive_semidefinite(cov):
    """P is positive semi-definite to rounding: a Cholesky factorisation whose pivots are
    all ≥ −1e-9 of P's largest diagonal entry (a pivot that small counts as 0). P is singular
    where the measurement is exact: the paper's one noise on x, y and θ leaves x_m − y_m and
    x_m − θ_m exact, and a correction takes P to 0 in those directions."""
    n = cov.shape[0]
    scale = 0.0
    for j in range(n):
        if not cov[j, j] >= 0.0:  # also catches NaN
            return False
        scale = max(scale, cov[j, j])
    tol = 1e-9 * scale
    low = np.zeros((n, n))
    for j in range(n):
        d = cov[j, j]
        for k in range(j):
            d -= low[j, k] * low[j, k]
        if d < -tol:
            return False
        if d <= tol:
            continue  # a zero pivot: this column of the factor stays 0
        low[j, j] = math.sqrt(d)
        for i in range(j + 1, n):
            e = cov[i, j]
            for k in range(j):
                e -= low[i, k] * low[j, k]
            low[i, j] = e / low[j, j]
    return True


@jit
def inverse_small(s):
    """S⁻¹ of a symmetric 1×1 or 2×2 S, and whether S is positive definite."""
    inv = np.empty_like(s)
    if s.shape[0] == 1:
        ok = s[0, 0] > 0.0
        if ok:
            inv[0, 0] = 1.0 / s[0, 0]
        return inv, ok
    det = s[0, 0] * s[1, 1] - s[0, 1] * s[1, 0]
    ok = s[0, 0] > 0.0 and det > 0.0
    if ok:
        inv[0, 0], inv[1, 1] = s[1, 1] / det, s[0, 0] / det
        inv[0, 1], inv[1, 0] = -s[0, 1] / det, -s[1, 0] / det
    return inv, ok
