"""Whole-body inverse kinematics: a configuration that puts soles, CoM and waist where a plan says.

Solved as a sequence of QPs (Gauss-Newton on the configuration manifold): at
iterate ``q`` find the tangent step ``dq`` (38,) minimising

    w_waist |J_waist dq - e_waist|^2 + w_posture |dq_joints - (q_posture - q_joints)|^2 + damping |dq|^2

subject to the hard tasks, linearised,

    J_foot dq = log6(M_foot(q)^-1 M_foot*)   (6 per foot, LOCAL frame),
    J_com dq  = c* - c(q)                    (3),

and the joint position limits ``lower <= q_joints + dq_joints <= upper``; then
``q <- integrate(q, dq)``. At convergence the hard tasks hold exactly and the
soft ones are at their constrained optimum, so the result is a deterministic
function of the targets (and the warm start's basin). Errors: m, rad.
The QP is solved with proxsuite (dense).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import proxsuite

from robot import RobotDescription

WAIST_WEIGHT = 1.0
POSTURE_WEIGHT = 1e-2
DAMPING = 1e-8


class InverseKinematicsError(RuntimeError):
    """The targets cannot be reached within the joint limits."""


@dataclass(frozen=True)
class InverseKinematicsSettings:
    tolerance: float = 1e-10  # step norm (rad or m) at which the iteration stops
    max_iterations: int = 100
    task_tolerance: float = 1e-7  # hard-task residual (m, rad) required at the end


class WholeBodyInverseKinematics:
    """Reusable solver (keeps pinocchio data and the QP object between calls)."""

    def __init__(self, robot: RobotDescription, settings: InverseKinematicsSettings | None = None):
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.settings = settings or InverseKinematicsSettings()
        self._solvers: dict[int, proxsuite.proxqp.dense.QP] = {}
        self._initialised: set[int] = set()

    def _qp(self, equality_count: int) -> proxsuite.proxqp.dense.QP:
        if equality_count not in self._solvers:
            qp = proxsuite.proxqp.dense.QP(self.model.nv, equality_count, self.model.nv - 6)
            qp.settings.eps_abs = 1e-12
            qp.settings.verbose = False
            self._solvers[equality_count] = qp
        return self._solvers[equality_count]

    def solve(
        self,
        initial_q: np.ndarray,
        foot_poses: dict[str, np.ndarray],
        com: np.ndarray | None = None,
        waist_rotation: np.ndarray | None = None,
        posture: np.ndarray | None = None,
    ) -> np.ndarray:
        model, data, robot = self.model, self.data, self.robot
        nv = model.nv
        posture = robot.half_sitting[7:] if posture is None else np.asarray(posture)
        targets = {foot: pin.SE3(pose[:3, :3], pose[:3, 3]) for foot, pose in foot_poses.items()}
        equality_count = 6 * len(targets) + (3 if com is not None else 0)
        qp = self._qp(equality_count)
        lower, upper = robot.limits.position_lower, robot.limits.position_upper
        inequality = np.zeros((nv - 6, nv))
        inequality[:, 6:] = np.eye(nv - 6)
        q = np.array(initial_q, dtype=float)
        q[7:] = np.clip(q[7:], lower, upper)
        for iteration in range(self.settings.max_iterations):
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            rows, residuals = [], []
            for foot, target in targets.items():
                frame_id = robot.feet[foot].sole_frame_id
                # d log6(T^-1 M(q)) = Jlog6(T^-1 M) J_local dq (right perturbation of M).
                offset = target.actInv(data.oMf[frame_id])
                jacobian = pin.getFrameJacobian(model, data, frame_id, pin.ReferenceFrame.LOCAL)
                rows.append(pin.Jlog6(offset) @ jacobian)
                residuals.append(-pin.log6(offset).vector)
            if com is not None:
                current_com = pin.centerOfMass(model, data, q, False)
                rows.append(pin.jacobianCenterOfMass(model, data, q, False))
                residuals.append(np.asarray(com) - current_com)
            equality_matrix = np.vstack(rows) if rows else np.zeros((0, nv))
            equality_vector = np.concatenate(residuals) if residuals else np.zeros(0)

            hessian = DAMPING * np.eye(nv)
            gradient = np.zeros(nv)
            hessian[6:, 6:] += POSTURE_WEIGHT * np.eye(nv - 6)
            gradient[6:] -= POSTURE_WEIGHT * (posture - q[7:])
            if waist_rotation is not None:
                base_rotation = data.oMi[1].rotation
                waist_error = pin.log3(base_rotation.T @ waist_rotation)
                waist_jacobian = np.zeros((3, nv))
                waist_jacobian[:, 3:6] = np.eye(3)
                hessian += WAIST_WEIGHT * waist_jacobian.T @ waist_jacobian
                gradient -= WAIST_WEIGHT * waist_jacobian.T @ waist_error

            box_lower = lower - q[7:]
            box_upper = upper - q[7:]
            if equality_count not in self._initialised:
                qp.init(hessian, gradient, equality_matrix, equality_vector, inequality, box_lower, box_upper)
                self._initialised.add(equality_count)
            else:
                qp.update(hessian, gradient, equality_matrix, equality_vector, inequality, box_lower, box_upper)
            qp.solve()
            status = qp.results.info.status
            if status != proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED:
                raise InverseKinematicsError(f"IK step QP not solved ({status}): targets out of reach or beyond joint limits")
            step = np.array(qp.results.x)
            q = pin.integrate(model, q, step)
            q[7:] = np.clip(q[7:], lower, upper)
            if np.linalg.norm(step) < self.settings.tolerance:
                break
        residual = self.task_residual(q, targets, com)
        if residual > self.settings.task_tolerance:
            raise InverseKinematicsError(
                f"IK did not reach its targets: residual {residual:.3e} after {self.settings.max_iterations} iterations"
            )
        return q

    def task_residual(self, q: np.ndarray, targets: dict[str, pin.SE3], com: np.ndarray | None) -> float:
        """Largest hard-task error (m or rad) at ``q``."""
        pin.framesForwardKinematics(self.model, self.data, q)
        errors = [
            np.max(np.abs(pin.log6(target.actInv(self.data.oMf[self.robot.feet[foot].sole_frame_id])).vector))
            for foot, target in targets.items()
        ]
        if com is not None:
            errors.append(np.max(np.abs(pin.centerOfMass(self.model, self.data, q) - np.asarray(com))))
        return float(max(errors, default=0.0))


def solve_inverse_kinematics(
    robot: RobotDescription,
    initial_q: np.ndarray,
    foot_poses: dict[str, np.ndarray],
    com: np.ndarray | None = None,
    waist_rotation: np.ndarray | None = None,
    posture: np.ndarray | None = None,
) -> np.ndarray:
    """One-shot convenience wrapper around ``WholeBodyInverseKinematics.solve``."""
    return WholeBodyInverseKinematics(robot).solve(initial_q, foot_poses, com, waist_rotation, posture)
