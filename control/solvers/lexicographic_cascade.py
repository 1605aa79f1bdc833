"""Lexicographic (strict-priority) least squares solved as a cascade of QPs.

Levels ``k = 0..K-1`` each hold rows ``A_k x ~ b_k``; every level shares the
inequalities ``l <= C x <= u``. Level ``k`` solves

    minimise    1/2 ||A_k x - b_k||^2 + 1/2 eps ||x||^2
    subject to  A_j x = A_j x*_j   for every j < k   (keep the optimum above)
                l <= C x <= u

with ``x*_j`` the solution of level ``j``. Fixing ``A_j x`` at its optimal value
(instead of ``b_j``) keeps the lower levels feasible when a higher level could
not be met exactly. The small damping ``eps`` makes each level strictly convex;
it is the only way a lower level can alter a higher one's residual and is
bounded by ``eps ||x||``.

Each level keeps its own solver instance so that every QP is warm-started from
the same level's previous solution.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from control.solvers.quadratic_program import QPSolution, QuadraticProgram
from control.tasks.task_rows import TaskRows


@dataclass
class CascadeResult:
    x: np.ndarray
    level_solutions: list[np.ndarray]
    solve_time: float  # s, summed over levels
    iterations: int


class LexicographicCascade:
    def __init__(self, solver_factory: Callable[[], object], damping: float = 1e-6):
        self.solver_factory = solver_factory
        self.damping = damping
        self._solvers: list = []

    def solve(
        self,
        levels: Sequence[TaskRows],
        inequality_matrix: np.ndarray,
        inequality_lower: np.ndarray,
        inequality_upper: np.ndarray,
    ) -> CascadeResult:
        n = levels[0].matrix.shape[1]
        while len(self._solvers) < len(levels):
            self._solvers.append(self.solver_factory())
        kept_rows: list[np.ndarray] = []
        kept_values: list[np.ndarray] = []
        x = np.zeros(n)
        level_solutions = []
        total_time, iterations = 0.0, 0
        for solver, level in zip(self._solvers, levels):
            A, b = level.matrix, level.target
            hessian = A.T @ A + self.damping * np.eye(n)
            gradient = -A.T @ b
            if kept_rows:
                equality_matrix = np.vstack(kept_rows)
                equality_vector = np.concatenate(kept_values)
            else:
                equality_matrix = np.zeros((0, n))
                equality_vector = np.zeros(0)
            program = QuadraticProgram(
                hessian, gradient, equality_matrix, equality_vector,
                inequality_matrix, inequality_lower, inequality_upper,
            )
            solution: QPSolution = solver.solve(program)
            x = solution.x
            total_time += solution.solve_time
            iterations += solution.iterations
            level_solutions.append(x.copy())
            kept_rows.append(A)
            kept_values.append(A @ x)
        return CascadeResult(x=x, level_solutions=level_solutions, solve_time=total_time, iterations=iterations)
