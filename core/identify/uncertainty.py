"""What the log determines, and how well: the Jacobian's rank and conditioning, the
covariance scaled by χ²ᵣ, the correlations, and α's profile interval.

- **Rank first.** The weighted Jacobian's columns are scaled to unit length and its singular
  values taken (from its QR factor R); a parameter with the largest share of a direction
  whose singular value is below ``RANK_TOL`` of the largest is not determined, and no
  standard error is formed with it.
- **Covariance** of the rest: C = χ²ᵣ·(JᵀJ)⁻¹, the other parameters held at their estimate
  (a conditional covariance). χ²ᵣ = Σr²/(N − p) scales it, so a misfit (χ²ᵣ > 1) widens every
  error rather than being ignored; the tests check it against a parametric bootstrap.
- **α's interval** is its profile's: ln α held at values around the estimate, the others
  refitted, ΔS = (S(α) − S_min)/χ²ᵣ; the 95 % interval is where ΔS ≤ 3.84 (χ²₁), found on
  the signed root ±√ΔS, which is nearly linear in ln α. A side where ΔS stays below 3.84 up
  to a factor ``PROFILE_SPAN`` is open: the profile is flat there and α is not determined.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .log import GridLog
from .output_error import OutputErrorFit, fit

RANK_TOL = 1e-9
CORR_OUT = 0.999  # |corr| at or above: the two are not separately determined
CORR_WARN = 0.95
CHI2_95 = 3.841458820694124  # the χ²₁ distribution's 95 % point
PROFILE_SPAN = 100.0


@dataclass(frozen=True)
class Spread:
    names: tuple[str, ...]  # the free parameters the covariance covers
    covariance: np.ndarray
    condition: float  # of the column-scaled Jacobian
    rank: int
    columns: int
    undetermined: tuple[str, ...]  # of a near-null direction

    def se(self, name: str) -> float:
        i = self.names.index(name)
        return float(np.sqrt(self.covariance[i, i]))

    def correlation(self) -> np.ndarray:
        """The correlations; NaN where a parameter has no variance (set aside)."""
        d = np.sqrt(np.diag(self.covariance))
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.covariance / np.outer(d, d)


def spread(result: OutputErrorFit, names: tuple[str, ...]) -> Spread:
    """The rank, condition and χ²ᵣ-scaled covariance of ``result``'s free parameters.

    J = Q·R (Householder, only R kept), so J's singular values and (JᵀJ)⁻¹ come from the
    p × p factor R, whatever the log's length. While R with its columns scaled to unit
    length has a singular value below ``RANK_TOL`` of its largest, the parameter with the
    largest share of that direction is set aside as undetermined; the covariance covers the
    rest (J's columns ``keep`` are Q·R[:, keep]: the same Q)."""
    free = tuple(n for n, f in zip(names, result.free, strict=True) if f)
    r = np.nan_to_num(np.linalg.qr(np.nan_to_num(result.jacobian), mode="r"))
    norms = np.linalg.norm(r, axis=0)
    blind = ~(norms > 0)  # a column of zeros: the log does not see the parameter at all
    norms[blind] = 1.0
    scaled = r / norms
    sv_all = np.linalg.svd(scaled, compute_uv=False)
    keep = [j for j in range(len(free)) if not blind[j]]
    undetermined = [free[j] for j in range(len(free)) if blind[j]]
    while keep:
        _, sv, vt = np.linalg.svd(scaled[:, keep], full_matrices=False)
        if sv[0] > 0 and sv[-1] >= RANK_TOL * sv[0]:
            break
        worst = keep[int(np.argmax(np.abs(vt[-1])))]
        undetermined.append(free[worst])
        keep.remove(worst)
    cov = np.full((len(free), len(free)), np.nan)
    if keep:
        inv = (vt.T / sv**2) @ vt  # (JᵀJ)⁻¹ of the scaled columns
        cov[np.ix_(keep, keep)] = result.chi2_reduced * inv / np.outer(norms[keep], norms[keep])
    cond = float(sv_all[0] / sv_all[-1]) if sv_all[-1] > 0 else float("inf")
    return Spread(free, cov, cond, len(keep), len(free), tuple(undetermined))


def _multiples(last: float):
    """1, 2, 3, 4.5, 7, … (each about 1.5 times the one before), up to ``last`` itself."""
    m = 1.0
    while m < last:
        yield m
        m = max(m + 1.0, round(1.5 * m))
    yield last


@dataclass(frozen=True)
class Profile:
    name: str
    points: list[tuple[float, float]]  # (ln α, ΔS)
    low: float | None  # the interval's ends [α]; None: open on that side
    high: float | None
    lower: OutputErrorFit | None = (
        None  # a refit with a lower S than the fit profiled: a better start
    )


def profile(log: GridLog, best: OutputErrorFit, index: int, name: str, step: float) -> Profile:
    """ln α (parameter ``index``) held at the estimate ± multiples of ``step``, the rest
    refitted from the neighbour's solution, out to where ΔS passes 3.84 on each side."""
    centre = best.p[index]
    scale = best.chi2_reduced
    points = [(centre, 0.0)]
    ends = []
    free = best.free.copy()
    free[index] = False
    span = np.log(PROFILE_SPAN)
    lower = None
    for sign in (-1.0, 1.0):
        p = best.p.copy()
        last = (0.0, 0.0)  # (offset, signed root)
        end = None
        for multiple in _multiples(span / step):
            offset = sign * min(multiple * step, span)
            p[index] = centre + offset
            refit = fit(log, p, free, max_nfev=60)
            p = refit.p.copy()
            if refit.cost < best.cost - 1e-6 * scale and (lower is None or refit.cost < lower.cost):
                lower = refit
            delta = max(refit.cost - best.cost, 0.0) / scale
            points.append((centre + offset, delta))
            root = np.sqrt(delta)
            if delta >= CHI2_95:
                z = np.sqrt(CHI2_95)
                frac = (z - last[1]) / (root - last[1])
                end = centre + last[0] + frac * (offset - last[0])
                break
            last = (offset, root)
            if abs(offset) >= span:
                break
        ends.append(None if end is None else float(np.exp(end)))
    points.sort()
    return Profile(name, points, ends[0], ends[1], lower)
