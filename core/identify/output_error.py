"""Output error: the parameters whose simulated pose best fits the recorded one.

The residuals are the pose's, each channel divided by its noise σ (:func:`.log.noise_sigma`),
r = (z_m − ẑ(p))/σ at every pose sample, and p minimises Σ r² by Levenberg–Marquardt
(scipy's ``least_squares``, MINPACK) with the exact Jacobian of the discrete trajectory
(:mod:`.trajectory`'s sensitivities). The initial state is estimated with the rest.
Any parameter may be held (``free`` false): it keeps its value and has no column.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from .log import GridLog
from .trajectory import N_PARAMS, simulate


@dataclass(frozen=True)
class OutputErrorFit:
    p: np.ndarray  # every parameter, the held ones included
    free: np.ndarray  # bool per parameter
    residuals: np.ndarray  # (m, 3) weighted
    jacobian: np.ndarray  # (3m, n_free) of the flattened weighted residuals
    cost: float  # Σ r²
    evaluations: int
    converged: bool
    diverged: bool = False  # the simulation at p went non-finite

    @property
    def dof(self) -> int:
        return self.residuals.size - int(self.free.sum())

    @property
    def chi2_reduced(self) -> float:
        return self.cost / max(self.dof, 1)


class _Problem:
    """The residuals and Jacobian of one log, the trajectory simulated once per p."""

    def __init__(self, log: GridLog, p: np.ndarray, free: np.ndarray) -> None:
        self.log, self.p0, self.free = log, p.copy(), free.copy()
        self.weight = 1.0 / log.sigma
        self._key: bytes | None = None
        self._value: tuple[np.ndarray, np.ndarray] | None = None
        self.simulations = 0
        self.diverged = False

    def full(self, x: np.ndarray) -> np.ndarray:
        p = self.p0.copy()
        p[self.free] = x
        return p

    def _evaluate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = x.tobytes()
        if key != self._key:
            self.simulations += 1
            log = self.log
            out = simulate(self.full(x), log.u, log.h, True, log.at, log.frac)
            self.diverged = out is None
            if out is None:  # diverged: a large, flat residual turns the step back
                m = len(log.pose)
                r = np.full((m, 3), 1e6)
                jac = np.zeros((3 * m, int(self.free.sum())))
            else:
                states, sens = out
                r = (log.pose - states[:, :3]) * self.weight
                sens = sens[:, :, self.free] if not self.free.all() else sens  # type: ignore[index]  # asked for
                sens *= -self.weight[None, :, None]
                jac = sens.reshape(-1, sens.shape[2])
            self._key, self._value = key, (r, jac)
        return self._value  # type: ignore[return-value]  # set with _key

    def residuals(self, x: np.ndarray) -> np.ndarray:
        return self._evaluate(x)[0].ravel()

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        return self._evaluate(x)[1]


def fit(
    log: GridLog, p: np.ndarray, free: np.ndarray | None = None, max_nfev: int = 200
) -> OutputErrorFit:
    """Levenberg–Marquardt from ``p`` over the ``free`` parameters (all by default)."""
    free = np.ones(N_PARAMS, bool) if free is None else np.asarray(free, bool)
    problem = _Problem(log, np.asarray(p, float), free)
    result = least_squares(
        problem.residuals, p[free], jac=problem.jacobian, method="lm", x_scale="jac",
        max_nfev=max_nfev, xtol=1e-10, ftol=1e-12,
    )  # fmt: skip
    r, jac = problem._evaluate(result.x)
    diverged = problem.diverged  # the trajectory at the result went non-finite: no fit
    return OutputErrorFit(
        p=problem.full(result.x),
        free=free,
        residuals=r,
        jacobian=jac,
        cost=float(np.sum(r**2)),
        evaluations=problem.simulations,
        converged=bool(result.status > 0) and not diverged,
        diverged=diverged,
    )
