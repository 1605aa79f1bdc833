"""CoM admittance (Eq. 4): the CoM reference the position schemes track.

    ddc* = ddc_ref + K_p,adm (z - z*)

(x, y only; ``z`` the measured ZMP, ``z*`` the DCM controller's output). The
CoM reference is this acceleration integrated forward from the planned CoM,
``dc*_{k+1} = dc*_k + ddc* dt``, ``c*_{k+1} = c*_k + dc*_k dt + ddc* dt^2/2``,
and pulled back to the plan by the same ``ddc_ref`` feed-forward, so that with
``z = z*`` it reproduces the plan exactly. The height is the planned one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class CoMAdmittance:
    gain: float  # K_p,adm, 1/s^2
    period: float  # s
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    acceleration: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def reset(self, position: np.ndarray, velocity: np.ndarray) -> None:
        self.position = np.array(position, dtype=float)
        self.velocity = np.array(velocity, dtype=float)
        self.acceleration = np.zeros(3)

    def step(
        self,
        reference_position: np.ndarray,
        reference_velocity: np.ndarray,
        reference_acceleration: np.ndarray,
        zmp: np.ndarray,
        desired_zmp: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Advance one period; returns the CoM reference ``(c*, dc*, ddc*)``."""
        acceleration = np.array(reference_acceleration, dtype=float)
        zmp_x, zmp_y = float(zmp[0]), float(zmp[1])
        dt = self.period
        position, velocity = self.position, self.velocity
        # Per axis in Python floats: the same operations, in the same order, as on (2,) arrays.
        for axis, measured in ((0, zmp_x), (1, zmp_y)):
            value = float(acceleration[axis])
            if math.isfinite(zmp_x) and math.isfinite(zmp_y):
                value += self.gain * (measured - float(desired_zmp[axis]))
            acceleration[axis] = value
            rate = float(velocity[axis])
            position[axis] += rate * dt + 0.5 * value * dt**2
            velocity[axis] = rate + value * dt
        position[2], velocity[2] = reference_position[2], reference_velocity[2]
        self.acceleration = acceleration
        return self.position.copy(), self.velocity.copy(), acceleration
