"""Task-space inverse dynamics as one weighted QP (controllers 2 and 3, section III-B).

Unknowns ``x = [dv (38), f_left (12), f_right (12)]``: the generalised
acceleration and the four corner forces (world, N) of each sole in contact. A
foot without contact has all its forces zero; its 12 variables are then left
out of the QP rather than pinned to 0 by 21 rows (the same optimum, with a
smaller KKT system): 62 variables in double support, 50 in single support.

Hard constraints (priority 0):
- floating-base rows of the dynamics ``M_u dv + h_u = (J_c^T G f)_u``
  (the actuated rows only define ``tau`` afterwards, so they are not constrained);
- for each foot, 6 rows: the contact acceleration constraint when it is in
  contact, otherwise its SE(3) tracking task ``J dv = a* + K_p e + K_d de - dJ v``;
- contact forces: friction pyramids and normal bounds (``RigidContact``);
- joint acceleration bounds from the position and velocity limits, and the torque
  limits ``|tau| <= tau_max`` with ``tau = M_a dv + h_a - (J_c^T G f)_a``.

Cost: ``sum_i w_i ||A_i dv - b_i||^2 + w_f ||f||^2 + w_a ||dv||^2``, the
weighted tasks (CoM 1e3, waist 1, posture 0.1, angular momentum 2e-2) and two
tiny regularisations that make the QP strictly convex (the internal forces of
double support are otherwise free).

Torques: ``tau = (M dv + h - J_c^T G f)[6:]`` (N m), so that the full rigid-body
dynamics ``M dv + h = S^T tau + J_c^T f`` holds at the solution. Infinite torque
limits (the position scheme, whose torques are only a feed-forward) leave no
torque rows at all.

The matrices are assembled into buffers allocated once per set of contacts
(their constant blocks, the zero blocks and the identity of the joint bounds,
written once); the ``QuadraticProgram`` a build returns views them and is valid
until the next build with the same contacts.
The weighted cost is one product ``H_dv = W^T W``, ``g_dv = -W^T w`` of the stacked
rows ``W = [sqrt(w_i) A_i]``, ``w = [sqrt(w_i) b_i]``.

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

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from control.contacts.contact import ContactConstraint, JointBoundConstraint
from control.contacts.rigid_contact import FORCE_SIZE, INEQUALITY_ROWS
from control.robot_evaluation import RobotEvaluation
from control.tasks.task import AccelerationTask
from qp.quadratic_program import QPError, QPSolution, QPSolver, QuadraticProgram



@dataclass
class WeightedTask:
    task: AccelerationTask
    weight: float


@dataclass
class InverseDynamicsSolution:
    acceleration: np.ndarray  # dv (38,)
    forces: dict[str, np.ndarray]  # foot -> (12,) corner forces, world
    torques: np.ndarray  # (32,)
    qp: QPSolution


@dataclass
class Layout:
    """Buffers and row blocks of the QP for one set of active contacts (indices into ``contacts``)."""

    active: tuple[int, ...]
    force_map: np.ndarray  # J_c^T G of the active contacts (38, 12 k)
    program: QuadraticProgram  # its arrays are filled in place at every build
    bound_rows: slice
    torque_rows: slice
    acceleration_diagonal: np.ndarray  # view of the hessian's dv diagonal


class AccelerationFormulation:
    def __init__(
        self,
        contacts: Sequence[ContactConstraint],
        foot_tasks: Sequence[AccelerationTask],
        weighted_tasks: Sequence[WeightedTask],
        joint_limits: JointBoundConstraint,
        torque_limits: np.ndarray,
        solver: QPSolver,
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
        self.joints = joint_limits.limits.velocity_columns  # the joint rates in dv, the torques' order
        self.nv = self.joints.stop  # dv is the model's whole tangent space
        self.joint_count = self.joints.stop - self.joints.start
        self.variable_count = self.nv + FORCE_SIZE * len(self.contacts)  # with every contact active
        self.last_program: QuadraticProgram | None = None
        self.relaxed_solves = 0  # steps solved again without the joint acceleration bounds
        self.unbounded_torque_solves = 0  # of which also without the torque limits
        self.last_solve_relaxed = False
        self._layouts: dict[tuple[int, ...], Layout] = {}
        self._layout: Layout | None = None
        self._weighted_rows: np.ndarray | None = None  # stacked sqrt(w_i) A_i, sized at the first build
        self._weighted_targets: np.ndarray | None = None

    def _allocate(self, active: tuple[int, ...]) -> Layout:
        nc, nf = len(self.contacts), FORCE_SIZE * len(active)
        n = self.nv + nf
        force_rows = INEQUALITY_ROWS * len(active)
        torque_rows = self.joint_count if np.any(np.isfinite(self.torque_limits)) else 0
        bound_rows = slice(force_rows, force_rows + self.joint_count)
        rows = force_rows + self.joint_count + torque_rows
        layout = Layout(
            active=active,
            force_map=np.zeros((self.nv, nf)),
            program=QuadraticProgram(
                hessian=np.zeros((n, n)),
                gradient=np.zeros(n),
                equality_matrix=np.zeros((self.joints.start + 6 * nc, n)),
                equality_vector=np.zeros(self.joints.start + 6 * nc),
                inequality_matrix=np.zeros((rows, n)),
                inequality_lower=np.zeros(rows),
                inequality_upper=np.zeros(rows),
            ),
            bound_rows=bound_rows,
            torque_rows=slice(bound_rows.stop, bound_rows.stop + torque_rows),
            acceleration_diagonal=np.zeros(0),
        )
        hessian = layout.program.hessian
        layout.acceleration_diagonal = hessian.reshape(-1)[: self.nv * (n + 1) : n + 1]  # H[i, i], i < nv (a view)
        layout.program.inequality_matrix[bound_rows, self.joints] = np.eye(self.joint_count)
        layout.program.hessian[self.nv:, self.nv:] = self.force_regularisation * np.eye(nf)
        return layout

    def build(self, evaluation: RobotEvaluation) -> QuadraticProgram:
        active = tuple(k for k, contact in enumerate(self.contacts) if contact.active)
        layout = self._layouts.get(active)
        if layout is None:
            layout = self._layouts[active] = self._allocate(active)
        self._layout = layout
        base = self.joints.start  # the free flyer's Newton-Euler rows of the dynamics
        M, h = evaluation.mass_matrix, evaluation.nonlinear_effects
        force_map = layout.force_map  # J_c^T G, (nv, nf)
        program = layout.program
        equality_matrix, equality_vector = program.equality_matrix, program.equality_vector
        inequality_matrix = program.inequality_matrix
        lower, upper = program.inequality_lower, program.inequality_upper
        for k, (contact, foot_task) in enumerate(zip(self.contacts, self.foot_tasks)):
            if contact.active:
                jacobian, target = contact.acceleration_constraint(evaluation)
            else:
                rows = foot_task.acceleration_rows(evaluation)
                jacobian, target = rows.matrix, rows.target
            equality_matrix[base + 6 * k : base + 6 * (k + 1), :self.nv] = jacobian
            equality_vector[base + 6 * k : base + 6 * (k + 1)] = target
        for position, k in enumerate(active):
            contact = self.contacts[k]
            columns = slice(FORCE_SIZE * position, FORCE_SIZE * (position + 1))
            force_map[:, columns] = contact.force_jacobian_transpose(evaluation)
            C, force_lower, force_upper = contact.force_inequalities()
            block = slice(INEQUALITY_ROWS * position, INEQUALITY_ROWS * (position + 1))
            inequality_matrix[block, self.nv + columns.start : self.nv + columns.stop] = C
            lower[block], upper[block] = force_lower, force_upper
        equality_matrix[:base, :self.nv] = M[:base]
        np.negative(force_map[:base], out=equality_matrix[:base, self.nv:])
        np.negative(h[:base], out=equality_vector[:base])

        # Joint acceleration bounds and torque limits.
        bounds = layout.bound_rows
        torques = layout.torque_rows
        limited = torques.stop > torques.start
        # the deceleration each joint's torque limit gives its own inertia caps the joint-limit stop
        deceleration = self.torque_limits / np.diagonal(M)[self.joints] if limited else None
        lower[bounds], upper[bounds] = self.joint_limits.acceleration_bounds(evaluation.q, evaluation.v, deceleration)
        if limited:
            inequality_matrix[torques, :self.nv] = M[self.joints]
            np.negative(force_map[self.joints], out=inequality_matrix[torques, self.nv:])
            np.subtract(-self.torque_limits, h[self.joints], out=lower[torques])
            np.subtract(self.torque_limits, h[self.joints], out=upper[torques])

        rows = [(weighted.task.acceleration_rows(evaluation), weighted.weight) for weighted in self.weighted_tasks]
        if self._weighted_rows is None:
            count = sum(r.matrix.shape[0] for r, _ in rows)
            self._weighted_rows, self._weighted_targets = np.zeros((count, self.nv)), np.zeros(count)
        stacked, targets = self._weighted_rows, self._weighted_targets
        start = 0
        for task_rows, weight in rows:
            stop = start + task_rows.matrix.shape[0]
            root = math.sqrt(weight)
            np.multiply(task_rows.matrix, root, out=stacked[start:stop])
            np.multiply(task_rows.target, root, out=targets[start:stop])
            start = stop
        hessian, gradient = program.hessian, program.gradient
        np.matmul(stacked.T, stacked, out=hessian[:self.nv, :self.nv])
        layout.acceleration_diagonal += self.acceleration_regularisation
        np.matmul(stacked.T, -targets, out=gradient[:self.nv])
        self.last_program = program
        return program

    def torques(self, evaluation: RobotEvaluation, acceleration: np.ndarray, forces: np.ndarray) -> np.ndarray:
        """``(M dv + h - J_c^T G f)[6:]`` (the joint rows) with ``f`` the forces of the contacts active at the last build."""
        generalised = evaluation.mass_matrix @ acceleration + evaluation.nonlinear_effects
        generalised -= self._layout.force_map @ forces
        return generalised[self.joints]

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
        acceleration = solution.x[:self.nv]
        forces = solution.x[self.nv:]
        named = {contact.name: np.zeros(FORCE_SIZE) for contact in self.contacts}
        for position, k in enumerate(self._layout.active):
            named[self.contacts[k].name] = forces[FORCE_SIZE * position : FORCE_SIZE * (position + 1)]
        return InverseDynamicsSolution(acceleration, named, self.torques(evaluation, acceleration, forces), solution)

    def without_joint_bounds(self, program: QuadraticProgram, torque_limits: bool = False) -> QuadraticProgram:
        """``program`` (of the last build) with its joint acceleration rows (and the torque rows) unbounded."""
        lower, upper = program.inequality_lower.copy(), program.inequality_upper.copy()
        layout = self._layout
        lower[layout.bound_rows], upper[layout.bound_rows] = -np.inf, np.inf
        if torque_limits:
            lower[layout.torque_rows], upper[layout.torque_rows] = -np.inf, np.inf
        return QuadraticProgram(
            program.hessian, program.gradient, program.equality_matrix, program.equality_vector,
            program.inequality_matrix, lower, upper,
        )

    def diagnostics(self) -> dict[str, int]:
        """Steps whose QP was solved again without the joint acceleration bounds (and the torque limits),
        and, behind an ``ActiveSetShortcut``, the QPs it solved by its KKT check and those it left to the solver."""
        counts = {"relaxed_solves": self.relaxed_solves, "unbounded_torque_solves": self.unbounded_torque_solves}
        for name in ("shortcut_solves", "solver_solves"):
            if hasattr(self.solver, name):
                counts[name] = getattr(self.solver, name)
        return counts

    def force_map(self) -> np.ndarray:
        """``J_c^T G`` (38 x 12 k) of the k contacts active at the last build."""
        return self._layout.force_map.copy()
