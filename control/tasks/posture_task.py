"""Posture regularisation of the 32 joints toward a reference posture (half-sitting), per-joint gains.

Velocity level: ``v_j = K_p (q*_j - q_j)``; acceleration level:
``dv_j = K_p (q*_j - q_j) + K_d (v*_j - v_j)`` with ``K_d = 2 sqrt(K_p)``
(Table I). Rows select ``v[6:]``; the free flyer is not regularised.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from control.robot_evaluation import RobotEvaluation
from control.tasks.task_rows import TaskRows


@dataclass
class PostureTask:
    name: str
    kp: np.ndarray  # (32,) 1/s or 1/s^2
    kd: np.ndarray  # (32,) 1/s
    posture: np.ndarray  # (32,) rad
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(32))

    def __post_init__(self) -> None:
        self.kp = np.broadcast_to(np.asarray(self.kp, dtype=float), (32,)).copy()
        self.kd = np.broadcast_to(np.asarray(self.kd, dtype=float), (32,)).copy()
        self._selection = np.hstack([np.zeros((32, 6)), np.eye(32)])

    def error(self, evaluation: RobotEvaluation) -> np.ndarray:
        return self.posture - evaluation.q[7:]

    def velocity_rows(self, evaluation: RobotEvaluation) -> TaskRows:
        return TaskRows(self.name, self._selection, self.velocity + self.kp * self.error(evaluation))

    def acceleration_rows(self, evaluation: RobotEvaluation) -> TaskRows:
        desired = self.kp * self.error(evaluation) + self.kd * (self.velocity - evaluation.v[6:])
        return TaskRows(self.name, self._selection, desired)
