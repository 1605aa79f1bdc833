"""Strict priority of the cascade on hand-made conflicting levels."""

import numpy as np
import pytest

from control.solvers.lexicographic_cascade import LexicographicCascade
from control.solvers.osqp_solver import OsqpSolver
from control.solvers.proxsuite_solver import ProxsuiteSolver
from control.tasks.task_rows import TaskRows


@pytest.mark.parametrize("factory", [lambda: ProxsuiteSolver(absolute_tolerance=1e-10), OsqpSolver])
def test_lower_level_never_degrades_a_higher_one(factory):
    cascade = LexicographicCascade(factory, damping=1e-9)
    levels = [
        TaskRows("sum", np.array([[1.0, 1.0, 0.0]]), np.array([1.0])),
        TaskRows("pull", np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]), np.array([5.0, 5.0])),
        TaskRows("third", np.array([[1.0, -1.0, 1.0]]), np.array([3.0])),
    ]
    C = np.array([[1.0, 0.0, 0.0]])
    result = cascade.solve(levels, C, np.array([-np.inf]), np.array([0.2]))  # x0 <= 0.2
    x = result.x
    # Level 0 exactly; level 1 is the constrained optimum x0 = 0.2, x1 = 0.8; level 2 uses the free x2.
    np.testing.assert_allclose(x[:2], [0.2, 0.8], atol=1e-6)
    np.testing.assert_allclose(x[0] - x[1] + x[2], 3.0, atol=1e-6)
    assert x[0] <= 0.2 + 1e-7


def test_infeasible_higher_level_is_kept_at_its_least_squares_optimum():
    cascade = LexicographicCascade(lambda: ProxsuiteSolver(absolute_tolerance=1e-10), damping=1e-9)
    # Level 0 cannot be met with x0 <= 0 (wants x0 = 1): its best is x0 = 0 and level 1 cannot move it.
    levels = [
        TaskRows("want one", np.array([[1.0, 0.0]]), np.array([1.0])),
        TaskRows("want minus", np.array([[1.0, 1.0]]), np.array([-4.0])),
    ]
    result = cascade.solve(levels, np.array([[1.0, 0.0]]), np.array([-np.inf]), np.array([0.0]))
    np.testing.assert_allclose(result.x, [0.0, -4.0], atol=1e-6)
    np.testing.assert_allclose(result.level_solutions[0][0], 0.0, atol=1e-6)
