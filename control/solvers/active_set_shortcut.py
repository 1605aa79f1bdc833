"""A QP solver front that first checks last step's active set by one KKT solve, else calls a QP solver.

For the strictly convex QP of ``QuadraticProgram``

    minimise 1/2 x^T H x + g^T x   subject to   A x = b,   l <= C x <= u,

guess that the inequality rows ``W`` are active (each at its upper or its lower
bound ``d_W``) and solve the equality-constrained problem's KKT system once:

    [H    A^T  C_W^T] [x  ]   [-g ]
    [A    0    0    ] [y  ] = [ b ]
    [C_W  0    0    ] [z_W]   [d_W]

(proxsuite's sign convention: ``H x + g + A^T y + C^T z = 0``, ``z_i > 0`` at an
upper bound, ``z_i < 0`` at a lower bound, ``z_i = 0`` off the active set). If
every KKT condition of the full QP holds to ``tolerance`` at that point —
stationarity and the equality rows (checked, not assumed from the solve),
every inequality row inside ``[l - tol, u + tol]``, each multiplier of ``W``
of its bound's sign (``>= -tol``), complementarity by construction — the point
is an optimum of the convex QP (the optimum when ``H`` is positive definite, as in
the TSID QP) to the same absolute tolerance the fallback solver is asked for, so
the solver is not called.

A whole-body QP at 1 kHz keeps its active set for hundreds of steps (the
corner forces at their minimum stay so, a joint at its limit stays so), so the
guess is the active set of the previous solution: the multipliers above
``tolerance`` of the fallback's last solution, or the guess that last passed.
It is never iterated on: one guess is checked, and anything else (a contact
switch, a new joint limit, a singular KKT matrix, a problem of new dimensions)
goes to the fallback solver, whose multipliers give the next guess. Rows with
an infinite bound cannot be active and are dropped from a guess.
``shortcut_solves`` and ``solver_solves`` count both outcomes.

The fallback's own answer is then replaced by the KKT point of its active set
when that point passes the same checks (``polished_solves`` counts them; a
problem with box ``bounds`` keeps the solver's answer; dependent active rows
are solved in the least-squares sense, ``kkt_point``). The returned optimum is
then a function of the program and the active set alone: ProxQP's iterates
round differently with the heap's layout (its vectorised kernels on buffers
whose alignment differs from one process to the next), so that the same program
and warm start gave answers about 1e-13 apart in two processes, and a run was
not bit-reproducible. The KKT solve is also exact to its round-off, where the
solver stops at its tolerance.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.linalg
from scipy.linalg import lapack

from qp.quadratic_program import QPSolution, QuadraticProgram

NO_ACTIVE_ROW = (np.zeros(0, dtype=int), np.zeros(0, dtype=bool))


class ActiveSetShortcut:
    def __init__(self, solver, tolerance: float = 1e-9):
        self.solver = solver  # anything with solve(QuadraticProgram) -> QPSolution
        self.tolerance = tolerance
        self.shortcut_solves = 0
        self.solver_solves = 0
        self.polished_solves = 0  # fallback answers replaced by the KKT point of their active set
        self._active = NO_ACTIVE_ROW  # (row indices, at upper bound) of the last solution
        self._dimensions: tuple[int, int, int] | None = None

    def solve(self, program: QuadraticProgram) -> QPSolution:
        start = time.perf_counter()
        if program.dimensions == self._dimensions:
            solution = self.kkt_point(program, *self._active)
            if solution is not None:
                self.shortcut_solves += 1
                solution.solve_time = time.perf_counter() - start
                return solution
        self._dimensions = None  # a failing solver leaves no guess behind
        solution = self.solver.solve(program)
        self.solver_solves += 1
        multipliers = solution.inequality_multipliers
        active = np.flatnonzero(np.abs(multipliers) > self.tolerance)
        self._active = (active, multipliers[active] > 0.0)
        self._dimensions = program.dimensions
        polished = None if program.bounds is not None else self.kkt_point(program, *self._active, dependent_rows=True)
        if polished is not None:
            polished.iterations = solution.iterations
            solution = polished
            self.polished_solves += 1
        solution.solve_time = time.perf_counter() - start
        return solution

    def kkt_point(self, program: QuadraticProgram, rows: np.ndarray, at_upper: np.ndarray,
                  dependent_rows: bool = False) -> QPSolution | None:
        """The QP's optimum if ``rows`` (at their upper bound where ``at_upper``) are its active set, else None.

        A singular KKT matrix (dependent active rows) gives None, or with ``dependent_rows`` the
        point of its least-squares solution (LAPACK's gelsd; the unique optimum when the rows are
        consistent, ``H`` being positive definite) with multipliers that split the dependent rows'
        share with their bounds' signs: the bounded least-squares fit (BVLS) of
        ``A^T y + C_W^T z_W = -(H x + g)``, ``z_W`` of each bound's sign. The checks below then apply alike.
        """
        H, g = program.hessian, program.gradient
        A, b = program.equality_matrix, program.equality_vector
        C, lower, upper = program.inequality_matrix, program.inequality_lower, program.inequality_upper
        bounds = np.where(at_upper, upper[rows], lower[rows])
        finite = np.isfinite(bounds)
        if not finite.all():
            rows, at_upper, bounds = rows[finite], at_upper[finite], bounds[finite]
        n, n_eq, count = H.shape[0], A.shape[0], rows.size
        size = n + n_eq + count
        active = C[rows]
        matrix = np.zeros((size, size))
        matrix[:n, :n] = H
        matrix[n : n + n_eq, :n] = A
        matrix[:n, n : n + n_eq] = A.T
        matrix[n + n_eq :, :n] = active
        matrix[:n, n + n_eq :] = active.T
        right = np.empty(size)
        np.negative(g, out=right[:n])
        right[n : n + n_eq] = b
        right[n + n_eq :] = bounds
        # (a C-ordered matrix is copied to Fortran order by the call: ``matrix`` stays for the residual)
        _, _, solution, info = lapack.dgesv(matrix, right)
        if info != 0:
            if not dependent_rows:
                return None  # singular: dependent active rows, left to the solver
            solution = self._dependent_rows_point(matrix, right, n, n_eq, at_upper)
        tolerance = self.tolerance
        # Stationarity, the equality rows and the active rows at their bounds, from the solve's residual.
        if not np.abs(matrix @ solution - right).max() <= tolerance:  # also False for NaN
            return None
        x, y, z_active = solution[:n], solution[n : n + n_eq], solution[n + n_eq :]
        if count:
            signed = np.where(at_upper, z_active, -z_active)
            if not signed.min() >= -tolerance:
                return None
        if C.shape[0]:
            values = C @ x
            if not max((values - upper).max(), (lower - values).max()) <= tolerance:
                return None
        z = np.zeros(C.shape[0])
        z[rows] = z_active
        return QPSolution(x=x.copy(), equality_multipliers=y.copy(), inequality_multipliers=z, iterations=0,
                          solve_time=0.0)

    @staticmethod
    def _dependent_rows_point(matrix: np.ndarray, right: np.ndarray, n: int, n_eq: int, at_upper: np.ndarray) -> np.ndarray:
        """(x, y, z_W) of a singular KKT system: x by least squares, the multipliers by BVLS with z_W's signs."""
        from scipy.optimize import lsq_linear

        x = scipy.linalg.lstsq(matrix, right, lapack_driver="gelsd")[0][:n]
        signs = np.where(at_upper, 1.0, -1.0)
        transposed = matrix[:n, n:] * np.concatenate([np.ones(n_eq), signs])  # [A^T, C_W^T S]
        lower = np.concatenate([np.full(n_eq, -np.inf), np.zeros(signs.size)])
        fit = lsq_linear(transposed, right[:n] - matrix[:n, :n] @ x, bounds=(lower, np.inf), method="bvls")
        return np.concatenate([x, fit.x[:n_eq], signs * fit.x[n_eq:]])
