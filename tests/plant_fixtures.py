"""The Exudyn plant's system mass matrix and right-hand side, for tests against pinocchio's closed forms."""

from contextlib import contextmanager

import numpy as np

from sim.exudyn_module import exu


@contextmanager
def _initialised_solver(plant):
    settings = exu.SimulationSettings()
    settings.solution.file.write = False
    solver = exu.MainSolverImplicitSecondOrder()
    solver.InitializeSolver(plant.mbs, settings)
    try:
        yield solver
    finally:
        solver.FinalizeSolver(plant.mbs, settings)


def plant_mass_matrix(plant) -> np.ndarray:
    """The plant's system mass matrix at its current coordinates (Exudyn's own assembly)."""
    with _initialised_solver(plant) as solver:
        solver.ComputeMassMatrix(plant.mbs)
        return np.array(solver.GetSystemMassMatrix())


def plant_right_hand_side(plant) -> np.ndarray:
    """The tree's generalised force (Exudyn's ODE2 right-hand side) at the plant's current state."""
    with _initialised_solver(plant) as solver:
        solver.ComputeODE2RHS(plant.mbs)
        return np.array(solver.GetSystemResidual())
