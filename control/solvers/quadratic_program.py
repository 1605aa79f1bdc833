"""The dense convex QP every formulation builds, and its solution.

    minimise    1/2 x^T H x + g^T x
    subject to  A x = b
                l <= C x <= u

``H`` (n x n) symmetric positive semi-definite, ``A`` (n_eq x n), ``C`` (n_in x n);
infinite bounds are allowed in ``l`` and ``u``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


class QPError(RuntimeError):
    """The QP solver did not return a solution (infeasible, max iterations, non-finite)."""


@dataclass
class QuadraticProgram:
    hessian: np.ndarray
    gradient: np.ndarray
    equality_matrix: np.ndarray
    equality_vector: np.ndarray
    inequality_matrix: np.ndarray
    inequality_lower: np.ndarray
    inequality_upper: np.ndarray

    @property
    def dimensions(self) -> tuple[int, int, int]:
        return (self.hessian.shape[0], self.equality_matrix.shape[0], self.inequality_matrix.shape[0])

    def objective(self, x: np.ndarray) -> float:
        return float(0.5 * x @ self.hessian @ x + self.gradient @ x)


@dataclass
class QPSolution:
    x: np.ndarray
    equality_multipliers: np.ndarray
    inequality_multipliers: np.ndarray
    iterations: int
    solve_time: float  # s, wall time inside the solver call
