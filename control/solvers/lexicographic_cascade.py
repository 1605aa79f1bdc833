"""Lexicographic (strict-priority) least squares solved as a cascade of QPs in nested null spaces.

Levels ``k = 0..K-1`` each hold rows ``A_k x ~ b_k``; every level shares the
inequalities ``l <= C x <= u``. The optimal set of level ``k`` given the levels
above is ``{x : A_j x = A_j x*_j, j <= k} ∩ {l <= C x <= u}``, an affine set cut
by the inequalities, so level ``k`` is solved on ``x = x*_{k-1} + N_{k-1} z``
with ``N_{k-1}`` an orthonormal basis of the null space of ``[A_0; ...; A_{k-1}]``:

    minimise    1/2 ||A_k N z - (b_k - A_k x*_{k-1})||^2 + 1/2 eps ||z||^2
    subject to  l - C x*_{k-1} <= C N z <= u - C x*_{k-1}

(``z = 0`` is feasible, so every level is feasible; the reduced bounds are
widened by the solver tolerance where needed so that it stays so numerically,
and the reduced rows are scaled to unit norm). Lower levels then cannot
change the higher levels' task values at all (``A_j N = 0``), which is the
strict priority, while the inequalities hold at every level. The damping
``eps`` makes each level strictly convex (the smallest change of ``x``).
Stacking equalities ``A_j x = A_j x*_j`` instead is equivalent in exact
arithmetic but, with saturated joint limits, degenerate enough for ProxQP and
OSQP to report infeasibility. The null spaces come from an SVD (rank tolerance
``rank_tolerance`` relative to the largest singular value).

A level below the first whose QP fails to converge leaves ``x`` unchanged (it
is reported in ``failed_levels``); a failure of level 0 raises.

Each level keeps its own solver instance so that each QP is warm-started from
the same level's previous solution.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from control.solvers.quadratic_program import QPError, QPSolution, QuadraticProgram
from control.tasks.task_rows import TaskRows

ZERO_ROW = 1e-10  # norm below which a reduced inequality row constrains nothing


@dataclass
class CascadeResult:
    x: np.ndarray
    level_solutions: list[np.ndarray]
    solve_time: float  # s, summed over levels
    iterations: int
    failed_levels: list[int]  # levels below 0 whose QP did not converge (they left x unchanged)


def null_space(matrix: np.ndarray, rank_tolerance: float) -> np.ndarray:
    """Orthonormal basis (n x (n - rank)) of the null space of ``matrix``."""
    _, singular, rows = np.linalg.svd(matrix, full_matrices=True)
    if singular.size == 0:
        return np.eye(matrix.shape[1])
    rank = int(np.sum(singular > rank_tolerance * singular[0]))
    return rows[rank:].T


class LexicographicCascade:
    def __init__(self, solver_factory: Callable[[], object], damping: float = 1e-6, rank_tolerance: float = 1e-9):
        self.solver_factory = solver_factory
        self.damping = damping
        self.rank_tolerance = rank_tolerance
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
        x = np.zeros(n)
        basis = np.eye(n)
        stacked: list[np.ndarray] = []
        level_solutions: list[np.ndarray] = []
        failed_levels: list[int] = []
        total_time, iterations = 0.0, 0
        for solver, level in zip(self._solvers, levels):
            if basis.shape[1] == 0:
                level_solutions.append(x.copy())  # no freedom left: the level cannot act
                continue
            A = level.matrix @ basis
            b = level.target - level.matrix @ x
            m = basis.shape[1]
            reduced = inequality_matrix @ basis
            # x*_{k-1} meets the bounds only to the solver's tolerance; rows that the higher
            # levels fixed (C N ~ 0) must not read as "0 >= 1e-12": keep z = 0 inside.
            lower = np.minimum(inequality_lower - inequality_matrix @ x, 0.0)
            upper = np.maximum(inequality_upper - inequality_matrix @ x, 0.0)
            # Unit rows: joints almost fixed by the levels above leave rows of norm ~1e-5,
            # which ProxQP's equilibration handles badly. Rows of norm ~0 constrain nothing.
            norms = np.linalg.norm(reduced, axis=1)
            kept = norms > ZERO_ROW
            scale = 1.0 / norms[kept]
            program = QuadraticProgram(
                hessian=A.T @ A + self.damping * np.eye(m),
                gradient=-A.T @ b,
                equality_matrix=np.zeros((0, m)),
                equality_vector=np.zeros(0),
                inequality_matrix=reduced[kept] * scale[:, None],
                inequality_lower=lower[kept] * scale,
                inequality_upper=upper[kept] * scale,
            )
            try:
                solution: QPSolution = solver.solve(program)
            except QPError:
                if not level_solutions:
                    raise
                # A lower level that does not converge (a degenerate null space with saturated
                # limits) leaves x*_{k-1}: feasible, and every higher level kept exactly.
                failed_levels.append(len(level_solutions))
                level_solutions.append(x.copy())
                stacked.append(level.matrix)
                if level is not levels[-1]:
                    basis = null_space(np.vstack(stacked), self.rank_tolerance)
                continue
            x = x + basis @ solution.x
            total_time += solution.solve_time
            iterations += solution.iterations
            level_solutions.append(x.copy())
            stacked.append(level.matrix)
            if level is not levels[-1]:
                basis = null_space(np.vstack(stacked), self.rank_tolerance)
        return CascadeResult(x, level_solutions, total_time, iterations, failed_levels)
