"""Centroidal angular-momentum regulation (Eq. 5, angular part).

``k_c = A_k v`` (kg m^2/s) with ``A_k`` the angular rows of the centroidal
momentum matrix; its rate is ``A_k dv + dA_k v``. The task imposes
``dk_c = dk* + K_P,am (k* - k_c)``, i.e. rows ``A_k dv = dk* + K_P,am (k* - k_c) - dA_k v``.
The paper regulates ``k* = 0``, ``dk* = 0``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from control.robot_evaluation import RobotEvaluation
from control.tasks.task_rows import TaskRows


@dataclass
class AngularMomentumTask:
    name: str
    kp: float
    momentum: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rate: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def set_reference(self, momentum: np.ndarray, rate: np.ndarray) -> None:
        self.momentum = np.asarray(momentum, dtype=float)
        self.rate = np.asarray(rate, dtype=float)

    def error(self, evaluation: RobotEvaluation) -> np.ndarray:
        return self.momentum - evaluation.centroidal_momentum[3:]

    def acceleration_rows(self, evaluation: RobotEvaluation) -> TaskRows:
        desired = self.rate + self.kp * self.error(evaluation)
        return TaskRows(self.name, evaluation.centroidal_matrix[3:], desired - evaluation.centroidal_drift[3:])
