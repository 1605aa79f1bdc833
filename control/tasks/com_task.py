"""Centre-of-mass tracking, with selectable axes (the IK separates height and horizontal part).

``c`` (m) and ``J_c`` come from the shared evaluation; the drift ``dJ_c v`` is
the linear part of ``dA_G v`` divided by the mass.

Velocity level: ``S J_c v = S (dc* + K_p (c* - c))``.
Acceleration level (Eq. 5, linear part divided by m):
``S J_c dv = S (ddc* + K_d (dc* - dc) + K_p (c* - c) - dJ_c v)``.
``S`` selects the axes (e.g. ``(2,)`` height, ``(0, 1)`` horizontal).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from control.robot_evaluation import RobotEvaluation
from control.tasks.task_rows import TaskRows


@dataclass
class CoMTask:
    name: str
    kp: float
    kd: float = 0.0
    axes: tuple[int, ...] = (0, 1, 2)
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    acceleration: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def set_reference(self, position: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray) -> None:
        self.position = np.asarray(position, dtype=float)
        self.velocity = np.asarray(velocity, dtype=float)
        self.acceleration = np.asarray(acceleration, dtype=float)

    def _selection(self) -> slice | list[int]:
        """The selected axes as a slice (a view, no copy) when they are consecutive, else a list."""
        axes = self.axes
        if axes and list(axes) == list(range(axes[0], axes[0] + len(axes))):
            return slice(axes[0], axes[0] + len(axes))
        return list(axes)

    def error(self, evaluation: RobotEvaluation) -> np.ndarray:
        return (self.position - evaluation.com)[self._selection()]

    def velocity_rows(self, evaluation: RobotEvaluation) -> TaskRows:
        axes = self._selection()
        target = self.velocity + self.kp * (self.position - evaluation.com)
        return TaskRows(self.name, evaluation.com_jacobian[axes], target[axes])

    def acceleration_rows(self, evaluation: RobotEvaluation) -> TaskRows:
        axes = self._selection()
        desired = (
            self.acceleration
            + self.kp * (self.position - evaluation.com)
            + self.kd * (self.velocity - evaluation.com_velocity)
        )
        return TaskRows(self.name, evaluation.com_jacobian[axes], (desired - evaluation.com_drift)[axes])
