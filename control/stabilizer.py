"""The position schemes' stabiliser (Fig. 2): DCM PI control (Eq. 3) then CoM admittance (Eq. 4).

Input: the reference sample and the measured CoM/DCM/ZMP. Output: the CoM
reference ``(c*, dc*, ddc*)`` the whole-body QP tracks, and ``z*`` for the logs.
"""

from __future__ import annotations

import numpy as np

from control.com_admittance import CoMAdmittance
from control.dcm_controller import DCMController
from control.gains import StabilizerGains
from control.reference_sample import ReferenceSample


class Stabilizer:
    def __init__(self, gains: StabilizerGains, omega: float, period: float):
        self.dcm_controller = DCMController(gains, omega, period)
        self.admittance = CoMAdmittance(gains.admittance, period)
        self.desired_zmp = np.full(3, np.nan)

    def reset(self, sample: ReferenceSample) -> None:
        self.dcm_controller.reset()
        self.admittance.reset(sample.com_position, sample.com_velocity)

    def step(self, sample: ReferenceSample, dcm: np.ndarray, zmp: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        self.desired_zmp = self.dcm_controller.desired_zmp(sample.zmp, sample.dcm, dcm, zmp)
        return self.admittance.step(
            sample.com_position, sample.com_velocity, sample.com_acceleration, zmp, self.desired_zmp
        )
