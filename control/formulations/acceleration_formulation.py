"""Task-space inverse dynamics as one weighted QP (controllers 2 and 3, section III-B).

Unknowns ``x = [dv (38), f_left (12), f_right (12)]``: the generalised
acceleration and the four corner forces (world, N) of each sole.

Hard constraints (priority 0):
- floating-base rows of the dynamics ``M_u dv + h_u = (J_c^T G f)_u``
  (the actuated rows only define ``tau`` afterwards, so they are not constrained);
- for each foot, 6 rows: the contact acceleration constraint when it is in
  contact, otherwise its SE(3) tracking task ``J dv = a* + K_p e + K_d de - dJ v``;
- contact forces: friction pyramids and normal bounds (``RigidContact``), all
  forces zero for a foot without contact;
- joint acceleration bounds from the position and velocity limits, and the torque
  limits ``|tau| <= tau_max`` with ``tau = M_a dv + h_a - (J_c^T G f)_a``.

Cost: ``sum_i w_i ||A_i dv - b_i||^2 + w_f ||f||^2 + w_a ||dv||^2``, the
weighted tasks (CoM 1e3, waist 1, posture 0.1, angular momentum 2e-2) and two
tiny regularisations that make the QP strictly convex (the internal forces of
double support are otherwise free).

Torques: ``tau = (M dv + h - J_c^T G f)[6:]`` (N m), so that the full rigid-body
dynamics ``M dv + h = S^T tau + J_c^T f`` holds at the solution.

Joint acceleration bounds and torque limits are the hard rows that a measured
state can make inconsistent with the contact and foot rows: a foot impact that
throws an ankle past its velocity limit asks it back within one period while
its contact asks it to stay on the ground; a fast swing far from its reference
asks more torque than the limits. When the QP is infeasible it is solved again
without the joint acceleration bounds, then also without the torque limits (the
plant saturates what exceeds them, and logs it); the dynamics, contact, foot and
force rows are always kept. Each such step is counted (``relaxed_solves``,
``unbounded_torque_solves``), never silent.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from control.contacts.rigid_contact import FORCE_SIZE, RigidContact
from control.robot_evaluation import RobotEvaluation
from control.solvers.quadratic_program import QPError, QPSolution, QuadraticProgram
from control.tasks.joint_limits import JointLimitBounds

NV = 38


@dataclass
class WeightedTask:
    task: object  # anything with acceleration_rows(evaluation)
    weight: float


@dataclass
class InverseDynamicsSolution:
    acceleration: np.ndarray  # dv (38,)
    forces: dict[str, np.ndarray]  # foot -> (12,) corner forces, world
    torques: np.ndarray  # (32,)
    qp: QPSolution


class AccelerationFormulation:
    def __init__(
        self,
        contacts: Sequence[RigidContact],
        foot_tasks: Sequence,
        weighted_tasks: Sequence[WeightedTask],
        joint_limits: JointLimitBounds,
        torque_limits: np.ndarray,
        solver,
        force_regularisation: float = 1e-5,
        acceleration_regularisation: float = 1e-8,
    ):
        if len(contacts) != len(foot_tasks):
            raise ValueError("one foot tracking task per contact is needed")
        self.contacts = list(contacts)
        self.foot_tasks = list(foot_tasks)
        self.weighted_tasks = list(weighted_tasks)
        self.joint_limits = joint_limits
        self.torque_limits = np.asarray(torque_limits, dtype=float)
        self.solver = solver
        self.force_regularisation = force_regularisation
        self.acceleration_regularisation = acceleration_regularisation
        self.variable_count = NV + FORCE_SIZE * len(self.contacts)
        self.last_program: QuadraticProgram | None = None
        self.relaxed_solves = 0  # steps solved again without the joint acceleration bounds
        self.unbounded_torque_solves = 0  # of which also without the torque limits
        self.last_solve_relaxed = False
        self._force_map = np.zeros((NV, self.variable_count - NV))

    def build(self, evaluation: RobotEvaluation) -> QuadraticProgram:
        n, nf = self.variable_count, self.variable_count - NV
        M, h = evaluation.mass_matrix, evaluation.nonlinear_effects
        force_map = self._force_map  # J_c^T G, (38, nf)
        equality_rows, equality_values = [], []
        force_rows, force_lower, force_upper = [], [], []
        for k, (contact, foot_task) in enumerate(zip(self.contacts, self.foot_tasks)):
            columns = slice(FORCE_SIZE * k, FORCE_SIZE * (k + 1))
            force_map[:, columns] = contact.force_jacobian_transpose(evaluation)
            if contact.active:
                jacobian, target = contact.acceleration_constraint(evaluation)
            else:
                rows = foot_task.acceleration_rows(evaluation)
                jacobian, target = rows.matrix, rows.target
            row = np.zeros((6, n))
            row[:, :NV] = jacobian
            equality_rows.append(row)
            equality_values.append(target)
            C, lower, upper = contact.force_inequalities()
            block = np.zeros((C.shape[0], n))
            block[:, NV + columns.start : NV + columns.stop] = C
            force_rows.append(block)
            force_lower.append(lower)
            force_upper.append(upper)
        dynamics = np.hstack([M[:6], -force_map[:6]])
        equality_matrix = np.vstack([dynamics, *equality_rows])
        equality_vector = np.concatenate([-h[:6], *equality_values])

        # Joint acceleration bounds and torque limits.
        acceleration_lower, acceleration_upper = self.joint_limits.acceleration_bounds(evaluation.q, evaluation.v)
        bound_rows = np.zeros((NV - 6, n))
        bound_rows[:, 6:NV] = np.eye(NV - 6)
        torque_rows = np.hstack([M[6:], -force_map[6:]])
        inequality_matrix = np.vstack([*force_rows, bound_rows, torque_rows])
        inequality_lower = np.concatenate([*force_lower, acceleration_lower, -self.torque_limits - h[6:]])
        inequality_upper = np.concatenate([*force_upper, acceleration_upper, self.torque_limits - h[6:]])

        hessian = np.zeros((n, n))
        gradient = np.zeros(n)
        for weighted in self.weighted_tasks:
            rows = weighted.task.acceleration_rows(evaluation)
            A = rows.matrix
            hessian[:NV, :NV] += weighted.weight * (A.T @ A)
            gradient[:NV] -= weighted.weight * (A.T @ rows.target)
        hessian[:NV, :NV] += self.acceleration_regularisation * np.eye(NV)
        hessian[NV:, NV:] += self.force_regularisation * np.eye(nf)
        program = QuadraticProgram(
            hessian, gradient, equality_matrix, equality_vector, inequality_matrix, inequality_lower, inequality_upper
        )
        self.last_program = program
        return program

    def torques(self, evaluation: RobotEvaluation, acceleration: np.ndarray, forces: np.ndarray) -> np.ndarray:
        generalised = evaluation.mass_matrix @ acceleration + evaluation.nonlinear_effects - self._force_map @ forces
        return generalised[6:]

    def solve(self, evaluation: RobotEvaluation, program: QuadraticProgram | None = None) -> InverseDynamicsSolution:
        program = self.build(evaluation) if program is None else program
        self.last_solve_relaxed = False
        try:
            solution = self.solver.solve(program)
        except QPError as error:
            relaxed = self.without_joint_bounds(program)
            try:
                solution = self.solver.solve(relaxed)
            except QPError:
                try:
                    solution = self.solver.solve(self.without_joint_bounds(program, torque_limits=True))
                except QPError:
                    raise QPError(
                        f"{error}; also infeasible without the joint acceleration bounds and torque limits"
                    ) from error
                self.unbounded_torque_solves += 1
            self.relaxed_solves += 1
            self.last_solve_relaxed = True
        acceleration = solution.x[:NV]
        forces = solution.x[NV:]
        named = {c.name: forces[FORCE_SIZE * k : FORCE_SIZE * (k + 1)] for k, c in enumerate(self.contacts)}
        return InverseDynamicsSolution(acceleration, named, self.torques(evaluation, acceleration, forces), solution)

    def without_joint_bounds(self, program: QuadraticProgram, torque_limits: bool = False) -> QuadraticProgram:
        """``program`` with its joint acceleration rows (and the torque rows) unbounded (same sizes)."""
        end = program.dimensions[2] if torque_limits else program.dimensions[2] - (NV - 6)
        rows = slice(program.dimensions[2] - 2 * (NV - 6), end)
        lower, upper = program.inequality_lower.copy(), program.inequality_upper.copy()
        lower[rows], upper[rows] = -np.inf, np.inf
        return QuadraticProgram(
            program.hessian, program.gradient, program.equality_matrix, program.equality_vector,
            program.inequality_matrix, lower, upper,
        )

    def force_map(self) -> np.ndarray:
        """``J_c^T G`` (38 x nf) of the last build."""
        return self._force_map.copy()
