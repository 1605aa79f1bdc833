"""The centroidal problem solved as a sequence of convex QPs: a difference-of-squares relaxation
of the lever-arm cross product, closed by trust regions that shrink each iteration (OSQP).

The only nonconvex term of ``planning.centroidal_problem`` is ``lever_k x F_k``.
Around the previous iterate (``lever0``, ``F0``), with ``d = lever - lever0`` (m)
and ``e = F - F0`` (units of m g), it is exactly

    lever x F = lever x F0 + lever0 x F - lever0 x F0 + d x e,

affine except for the six products ``d_a e_b`` (a != b) of ``d x e``. Each is a
difference of convex squares, ``d_a e_b = (u^2 - w^2) / 4`` with ``u = d_a + e_b``
and ``w = d_a - e_b``, and each square ``u^2`` is replaced by an auxiliary
variable ``s_u`` bounded, on the trust region ``|u| <= r``, between the tangents
of ``u^2`` at ``u = -r, 0, r`` (below) and its chord ``r^2`` (above): a convex
(polyhedral) relaxation whose gap ``u^2 - s_u`` is at most ``r^2 / 4``. A soft
weight on ``s_u + s_w`` (``soft_constraint_weight``, in the units of J;
momentumopt's 1e4 belongs to its own cost scaling and here only slowed OSQP down
about eightfold for the same optimum) pulls the auxiliaries onto the tangents,
so at a fixed point (``u = w = 0``) the gap is exactly zero; the radius is ``r_i = r_0 theta^i`` (theta = 0.15, momentumopt's
threshold raised to the iteration number). Iterations stop after at least
``refinements`` refinements once the gap (in N m of angular-momentum rate) and
the step are below tolerance. Each convex problem is a QP solved by OSQP
(warm started) to ``osqp_tolerance`` and then polished (OSQP's active-set KKT
solve, exact when it succeeds; with a coarser ``osqp_tolerance`` a QP whose
polishing fails is solved again to 1e-6: an inexact iterate would leave residuals
that the next, smaller, trust region cannot absorb); its cost is the problem's J plus the soft term, and the
reported objective is J alone.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import osqp
import scipy.sparse as sp

from planning.centroidal_problem import CentroidalProblem

# (lever axis a, force axis b, cross-product component, sign): (lever x F)_i = sum sign * lever_a F_b
OSQP_RHO = 1.0  # initial ADMM step: fewer iterations than the default 0.1 on these problems (measured)
OSQP_MAX_ITERATIONS = 200000
FINAL_TOLERANCE = 1e-6  # OSQP eps of the re-solve when polishing failed
CROSS_PRODUCT_TERMS = ((1, 2, 0, 1.0), (2, 1, 0, -1.0), (2, 0, 1, 1.0), (0, 2, 1, -1.0), (0, 1, 2, 1.0), (1, 0, 2, -1.0))


class ConvexSolverError(RuntimeError):
    """A convex subproblem was not solved (infeasible, or OSQP stopped early)."""


@dataclass
class SolverReport:
    """What both solvers report: objective J, exact residuals, iterations, wall times (s)."""

    solver: str
    objective: float
    residuals: dict[str, float]
    friction_violation: dict[str, float]
    iterations: int
    wall_time: float  # total: problem transcription + solves
    solve_time: float  # solver calls only
    x: np.ndarray = field(repr=False)
    history: list[dict[str, float]] = field(default_factory=list, repr=False)
    relaxation_gap: float = 0.0  # N m, |relaxed - exact| lever-arm moment at the last iterate
    inner_iterations: int = 0  # OSQP (ADMM) or IPOPT iterations in total


class TrustRegionSolver:
    """Sequential convex relaxation of a ``CentroidalProblem`` (see the module docstring)."""

    def __init__(self, problem: CentroidalProblem):
        self.problem = problem
        settings = problem.settings
        self.theta = settings.trust_region_threshold
        self.initial_radius = settings.initial_trust_region
        self.soft_weight = settings.soft_constraint_weight
        self.minimum_refinements = settings.refinements
        self.maximum_refinements = max(settings.refinements, settings.max_refinements)
        self.gap_tolerance = settings.relaxation_tolerance
        self.step_tolerance = settings.step_tolerance
        self.tolerance = settings.osqp_tolerance
        self.product_count = len(CROSS_PRODUCT_TERMS) * problem.interval_count

    # Each product p (interval k, term t) has two squares: column n + 2 p (u) and n + 2 p + 1 (w).
    def _product_maps(self):
        """Per product: the rows of the lever component and of the force component (sparse maps
        from x), the map s -> sum sign (s_u - s_w)/4 into the stacked cross product (3N), and
        the indices of those components in the stacked lever and force vectors."""
        problem = self.problem
        lever_rows, force_rows, mix_rows, mix_cols, mix_vals = [], [], [], [], []
        for k in range(problem.interval_count):
            for t, (a, b, component, sign) in enumerate(CROSS_PRODUCT_TERMS):
                p = len(CROSS_PRODUCT_TERMS) * k + t
                lever_rows.append(3 * k + a)
                force_rows.append(3 * k + b)
                mix_rows += [3 * k + component] * 2
                mix_cols += [2 * p, 2 * p + 1]
                mix_vals += [sign / 4.0, -sign / 4.0]
        lever = problem.lever_matrix[lever_rows]
        force = problem.force_matrix[force_rows]
        mix = sp.csr_matrix((mix_vals, (mix_rows, mix_cols)), shape=(3 * problem.interval_count, 2 * self.product_count))
        return lever, force, mix, np.array(lever_rows), np.array(force_rows)

    def solve(self, initial_x: np.ndarray | None = None) -> SolverReport:
        problem = self.problem
        start = time.perf_counter()
        n = problem.variable_count
        squares = 2 * self.product_count
        lever_map, force_map, mix, lever_index, force_index = self._product_maps()
        hessian, gradient, constant = problem.quadratic_cost()
        hessian = sp.block_diag([hessian, sp.csc_matrix((squares, squares))], format="csc")
        gradient = np.concatenate([gradient, self.soft_weight * np.ones(squares)])
        upper_hessian = sp.triu(hessian, format="csc")
        # Square rows: u = (lever_a - e... ) see module docstring; G_u = L_a + F_b, G_w = L_a - F_b.
        square_matrix = sp.vstack([lever_map + force_map, lever_map - force_map]).tocsr()
        order = np.argsort(np.concatenate([2 * np.arange(self.product_count), 2 * np.arange(self.product_count) + 1]))
        square_matrix = square_matrix[order]  # row j <-> square column j (u, w interleaved)
        identity = sp.identity(squares, format="csr")
        inequality = sp.hstack([problem.inequality_matrix, sp.csr_matrix((problem.inequality_matrix.shape[0], squares))])
        selection = problem.bilinear_selection

        x = problem.initial_guess() if initial_x is None else np.array(initial_x, dtype=float)
        z = np.concatenate([x, np.zeros(squares)])
        dual = None
        history = []
        solve_time = 0.0
        inner = 0
        iteration = 0
        while True:
            radius = self.initial_radius * self.theta**iteration
            lever0 = problem.lever(x)  # (N, 3)
            force0 = problem.total_force(x)
            # Linearised cross product: lever x F0 + lever0 x F - lever0 x F0 (+ relaxed d x e).
            force_skew = sp.block_diag([_skew(f) for f in force0], format="csr")
            lever_skew = sp.block_diag([_skew(c) for c in lever0], format="csr")
            linear = -force_skew @ problem.lever_matrix + lever_skew @ problem.force_matrix
            constant_part = np.cross(problem.lever_offset.reshape(-1, 3), force0).ravel() - np.cross(lever0, force0).ravel()
            equality = sp.hstack([problem.equality_matrix + selection @ linear, selection @ mix])
            equality_rhs = problem.equality_vector - selection @ constant_part
            # Centre of each square's affine argument: u = G x - g.
            centre_lever = (lever0.ravel() - problem.lever_offset)[lever_index]
            centre_force = force0.ravel()[force_index]
            centre = np.empty(squares)
            centre[0::2] = centre_lever + centre_force
            centre[1::2] = centre_lever - centre_force
            trust = sp.hstack([square_matrix, sp.csr_matrix((squares, squares))])
            tangent_up = sp.hstack([-2.0 * radius * square_matrix, identity])  # s - 2 r u >= -r^2
            tangent_down = sp.hstack([2.0 * radius * square_matrix, identity])  # s + 2 r u >= -r^2
            bounds = sp.hstack([sp.csr_matrix((squares, n)), identity])
            matrix = sp.vstack([equality, inequality, trust, tangent_up, tangent_down, bounds], format="csc")
            lower = np.concatenate([
                equality_rhs,
                problem.inequality_lower,
                centre - radius,
                -radius**2 - 2.0 * radius * centre,
                -radius**2 + 2.0 * radius * centre,
                np.zeros(squares),
            ])
            upper = np.concatenate([
                equality_rhs,
                problem.inequality_upper,
                centre + radius,
                np.full(squares, np.inf),
                np.full(squares, np.inf),
                np.full(squares, radius**2),
            ])
            tic = time.perf_counter()
            z_start, dual_start = z, dual
            z, dual, qp_iterations, polish = self._solve_qp(
                upper_hessian, gradient, matrix, lower, upper, z_start, dual_start, iteration, radius, self.tolerance
            )
            if polish != 1 and self.tolerance > FINAL_TOLERANCE:
                # Not polished to an exact KKT point: an inexact iterate would leave a residual that
                # the next, smaller, trust regions cannot absorb. Solve this QP tightly instead.
                z, dual, more, polish = self._solve_qp(
                    upper_hessian, gradient, matrix, lower, upper, z, dual, iteration, radius, FINAL_TOLERANCE
                )
                qp_iterations += more
            solve_time += time.perf_counter() - tic
            inner += qp_iterations
            new_x = z[:n]
            step = float(max(np.max(np.abs(problem.lever(new_x) - lever0)), np.max(np.abs(problem.total_force(new_x) - force0))))
            relaxed = linear @ new_x + constant_part + mix @ z[n:]
            exact = problem.exact_bilinear(new_x)
            gap = float(np.max(np.abs(relaxed - exact))) * problem.weight
            x = new_x
            history.append({
                "iteration": iteration, "radius": radius, "objective": problem.objective(x), "gap": gap,
                "step": step, "qp_iterations": qp_iterations, "polish": polish,
            })
            refinements = iteration
            converged = gap <= self.gap_tolerance and step <= self.step_tolerance
            if refinements >= self.minimum_refinements and (converged or refinements >= self.maximum_refinements):
                break
            iteration += 1
        total = time.perf_counter() - start
        return SolverReport(
            solver="trust-region relaxation (OSQP)",
            objective=problem.objective(x),
            residuals=problem.residuals(x),
            friction_violation=problem.friction_violation(x),
            iterations=len(history),
            wall_time=total,
            solve_time=solve_time,
            x=x,
            history=history,
            relaxation_gap=history[-1]["gap"],
            inner_iterations=inner,
        )


    def _solve_qp(self, upper_hessian, gradient, matrix, lower, upper, z, dual, iteration, radius, tolerance):
        """One convex subproblem with OSQP, warm started from the previous primal-dual pair."""
        solver = osqp.OSQP()
        solver.setup(
            upper_hessian, gradient, matrix, lower, upper,
            eps_abs=tolerance, eps_rel=tolerance, polishing=True, polish_refine_iter=10,
            rho=OSQP_RHO, max_iter=OSQP_MAX_ITERATIONS, verbose=False, warm_starting=True,
        )
        if dual is not None:
            solver.warm_start(x=z, y=dual)
        else:
            solver.warm_start(x=z)
        result = solver.solve(raise_error=False)
        if result.info.status_val != osqp.SolverStatus.OSQP_SOLVED:
            raise ConvexSolverError(
                f"trust-region iteration {iteration}: OSQP status '{result.info.status}' "
                f"(radius {radius:.2e}); the relaxed centroidal problem has no solution"
            )
        return np.array(result.x), np.array(result.y), result.info.iter, result.info.status_polish


def _skew(vector: np.ndarray) -> np.ndarray:
    x, y, z = vector
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
