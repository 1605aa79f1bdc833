"""Active-set shortcut: a passed guess is the QP's optimum (KKT, proxsuite, OSQP); a wrong one goes to the solver."""

import numpy as np
import pytest

from control.solvers.active_set_shortcut import ActiveSetShortcut
from qp.osqp_solver import OsqpSolver
from qp.proxsuite_solver import ProxsuiteSolver
from qp.quadratic_program import QPError, QuadraticProgram
from tests.qp.test_proxsuite_solver import assert_kkt, random_program


def shortcut():
    return ActiveSetShortcut(ProxsuiteSolver(absolute_tolerance=1e-11, check_duality_gap=True), tolerance=1e-9)


def two_sided(seed):
    """A random QP with lower and upper bounds, some of each active at the optimum."""
    program = random_program(seed, n=14, n_eq=3, n_in=10)
    rng = np.random.default_rng(seed)
    program.inequality_lower = -rng.uniform(0.0, 0.3, 10)
    program.inequality_upper = rng.uniform(0.0, 0.3, 10)
    return program


def nearby(program, shift):
    """The same QP with the gradient moved by ``shift`` (its active set stays for a small shift)."""
    return QuadraticProgram(
        program.hessian, program.gradient + shift, program.equality_matrix, program.equality_vector,
        program.inequality_matrix, program.inequality_lower, program.inequality_upper,
    )


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_kept_active_set_is_solved_without_the_solver_and_is_the_optimum(seed):
    front = shortcut()
    program = two_sided(seed)
    front.solve(program)
    assert (front.solver_solves, front.shortcut_solves) == (1, 0)  # no guess yet
    moved = nearby(program, 1e-4)
    solution = front.solve(moved)
    assert (front.solver_solves, front.shortcut_solves) == (1, 1)
    assert solution.iterations == 0
    values = moved.inequality_matrix @ solution.x
    z = solution.inequality_multipliers
    # Both bound sides occur in the test case; the multipliers have their bound's sign.
    at_upper, at_lower = z > 1e-9, z < -1e-9
    assert at_upper.any() and at_lower.any()
    np.testing.assert_allclose(values[at_upper], moved.inequality_upper[at_upper], atol=1e-9)
    np.testing.assert_allclose(values[at_lower], moved.inequality_lower[at_lower], atol=1e-9)
    multipliers = solution.equality_multipliers
    stationarity = (moved.hessian @ solution.x + moved.gradient + moved.equality_matrix.T @ multipliers
                    + moved.inequality_matrix.T @ z)
    assert np.max(np.abs(stationarity)) < 1e-9
    assert np.max(np.abs(moved.equality_matrix @ solution.x - moved.equality_vector)) < 1e-9
    assert np.all(values <= moved.inequality_upper + 1e-9) and np.all(values >= moved.inequality_lower - 1e-9)
    # The same optimum as both QP solvers called cold.
    np.testing.assert_allclose(solution.x, ProxsuiteSolver(absolute_tolerance=1e-11).solve(moved).x, atol=1e-8)
    np.testing.assert_allclose(solution.x, OsqpSolver().solve(moved).x, atol=1e-6)


def test_a_changed_active_set_goes_to_the_solver_and_gives_the_next_guess():
    front = shortcut()
    program = random_program(0)
    first = front.solve(program)
    assert np.any(first.inequality_multipliers > 1e-6)
    # Every upper bound far away: no row is active any more, the kept guess fails its check.
    loose = QuadraticProgram(
        program.hessian, program.gradient, program.equality_matrix, program.equality_vector,
        program.inequality_matrix, program.inequality_lower, program.inequality_upper + 100.0,
    )
    solution = front.solve(loose)
    assert (front.solver_solves, front.shortcut_solves) == (2, 0)
    np.testing.assert_allclose(solution.x, OsqpSolver().solve(loose).x, atol=1e-6)
    # The solver's (empty) active set is the next guess, and it holds.
    again = front.solve(nearby(loose, 1e-3))
    assert (front.solver_solves, front.shortcut_solves) == (2, 1)
    assert np.all(again.inequality_multipliers == 0.0)
    unconstrained = np.linalg.solve(
        np.block([[loose.hessian, loose.equality_matrix.T], [loose.equality_matrix, np.zeros((3, 3))]]),
        np.concatenate([-(loose.gradient + 1e-3), loose.equality_vector]),
    )[:12]
    np.testing.assert_allclose(again.x, unconstrained, atol=1e-10)


def test_rows_whose_bound_became_infinite_are_dropped_from_the_guess():
    front = shortcut()
    program = random_program(0)
    front.solve(program)
    active = np.flatnonzero(front.solve(program).inequality_multipliers > 1e-9)  # second solve: the shortcut
    assert front.shortcut_solves == 1 and active.size >= 2
    upper = program.inequality_upper.copy()
    upper[active[0]] = np.inf  # that row cannot be active any more (a relaxed joint bound)
    relaxed = QuadraticProgram(
        program.hessian, program.gradient, program.equality_matrix, program.equality_vector,
        program.inequality_matrix, program.inequality_lower, upper,
    )
    solution = front.solve(relaxed)
    np.testing.assert_allclose(solution.x, OsqpSolver().solve(relaxed).x, atol=1e-6)
    assert abs(solution.inequality_multipliers[active[0]]) < 1e-9


def test_the_solver_result_keeps_its_kkt_conditions_and_an_infeasible_problem_still_raises():
    front = shortcut()
    program = random_program(0)
    assert_kkt(program, front.solve(program))
    assert_kkt(program, front.solve(program))  # through the shortcut
    infeasible = random_program(2, n=3, n_eq=0, n_in=2)
    infeasible.inequality_matrix = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    infeasible.inequality_lower = np.full(2, -np.inf)
    infeasible.inequality_upper = np.array([-1.0, -1.0])  # x <= -1 and x >= 1
    with pytest.raises(QPError):
        ActiveSetShortcut(ProxsuiteSolver()).solve(infeasible)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_solver_answer_is_replaced_by_the_exact_kkt_point_of_its_active_set(seed):
    """The returned optimum is a function of the program and the active set alone (bit for bit)."""
    program = two_sided(seed)
    solver = ProxsuiteSolver(absolute_tolerance=1e-9)
    raw = solver.solve(program)
    front = ActiveSetShortcut(ProxsuiteSolver(absolute_tolerance=1e-9), tolerance=1e-9)
    solution = front.solve(program)
    assert (front.solver_solves, front.polished_solves, front.shortcut_solves) == (1, 1, 0)
    assert solution.iterations == raw.iterations > 0
    active = np.flatnonzero(np.abs(raw.inequality_multipliers) > 1e-9)
    exact = front.kkt_point(program, active, raw.inequality_multipliers[active] > 0.0)
    assert solution.x.tobytes() == exact.x.tobytes()
    assert solution.inequality_multipliers.tobytes() == exact.inequality_multipliers.tobytes()
    # Within the solver's tolerance of its own answer, with a KKT residual at round-off.
    np.testing.assert_allclose(solution.x, raw.x, atol=1e-7)
    z = solution.inequality_multipliers
    stationarity = (program.hessian @ solution.x + program.gradient
                    + program.equality_matrix.T @ solution.equality_multipliers + program.inequality_matrix.T @ z)
    assert np.abs(stationarity).max() < 1e-12
    values = program.inequality_matrix @ solution.x
    assert np.all(values <= program.inequality_upper + 1e-12) and np.all(values >= program.inequality_lower - 1e-12)
    np.testing.assert_allclose(values[z > 0], program.inequality_upper[z > 0], atol=1e-12)
    np.testing.assert_allclose(values[z < 0], program.inequality_lower[z < 0], atol=1e-12)


def test_dependent_active_rows_are_polished_with_multipliers_of_their_bounds_signs():
    """min 1/2 |x - (2, 1.1)|^2, x0 <= 1, x1 <= 1, x0 + x1 <= 2: x* = (1, 1), all three rows active and
    dependent, C^T z = (1, 0.1). The minimum-norm split (z = (0.633, -0.267, 0.367)) has a wrong sign; the
    polish must find one with z >= 0, which exists (z = (0.9, 0, 0.1), for one)."""
    program = QuadraticProgram(
        np.eye(2), -np.array([2.0, 1.1]), np.zeros((0, 2)), np.zeros(0),
        np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]), np.full(3, -np.inf), np.array([1.0, 1.0, 2.0]),
    )
    singular = ActiveSetShortcut(ProxsuiteSolver()).kkt_point(program, np.arange(3), np.ones(3, dtype=bool))
    assert singular is None  # the shortcut's own path leaves a singular KKT matrix to the solver
    front = ActiveSetShortcut(ProxsuiteSolver(), tolerance=1e-9)
    solution = front.solve(program)
    z = solution.inequality_multipliers
    np.testing.assert_allclose(solution.x, [1.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(program.inequality_matrix.T @ z, [1.0, 0.1], atol=1e-12)
    assert z.min() >= -1e-12 and front.polished_solves == 1  # (proxsuite's own split leaves row 1 inactive)
    # All three rows taken as active: the singular KKT system that dependent_rows solves.
    forced = front.kkt_point(program, np.arange(3), np.ones(3, dtype=bool), dependent_rows=True)
    np.testing.assert_allclose(forced.x, [1.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(program.inequality_matrix.T @ forced.inequality_multipliers, [1.0, 0.1], atol=1e-12)
    assert forced.inequality_multipliers.min() >= -1e-12
    minimum_norm = np.linalg.lstsq(program.inequality_matrix.T, [1.0, 0.1], rcond=None)[0]
    assert minimum_norm.min() < -0.2  # the case the bounded fit exists for
