"""Read one control sample of a planned ``Reference`` in the form the tasks take.

Foot placements are ``pin.SE3`` built from the stored sole position and
quaternion (xyzw); twists and accelerations are the stored world-aligned
``[linear, angular]`` 6-vectors. The waist angular velocity, not stored, is the
finite difference ``log3(R_{k+1} R_k^T) / dt`` of the stored orientations (0 at
the last sample).

None of this depends on the robot's state, so the reader converts every sample
once, when it is made (rotation matrices and rotation vectors by
``scipy.spatial.transform.Rotation``, vectorised over the run), and a control
step only reads rows: the arrays a sample holds are read-only views.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.spatial.transform import Rotation

from planning.reference import Reference
from robot.talos import FOOT_NAMES


@dataclass
class FootSample:
    placement: pin.SE3
    twist: np.ndarray  # (6,)
    acceleration: np.ndarray  # (6,)
    in_contact: bool


@dataclass
class ReferenceSample:
    index: int
    time: float
    com_position: np.ndarray
    com_velocity: np.ndarray
    com_acceleration: np.ndarray
    zmp: np.ndarray
    dcm: np.ndarray
    angular_momentum: np.ndarray
    angular_momentum_rate: np.ndarray
    waist_rotation: np.ndarray
    waist_angular_velocity: np.ndarray
    posture: np.ndarray
    feet: dict[str, FootSample]


def _read_only(array: np.ndarray) -> np.ndarray:
    array = np.ascontiguousarray(array, dtype=float)
    array.setflags(write=False)
    return array


class ReferenceReader:
    def __init__(self, reference: Reference):
        self.reference = reference
        self.count = reference.sample_count
        self.period = reference.period
        self.contacts = {foot: reference.contact(foot) for foot in FOOT_NAMES}
        r = reference.channels
        self._foot_rotations = {
            foot: _read_only(Rotation.from_quat(r[f"{foot}_orientation"]).as_matrix()) for foot in FOOT_NAMES
        }
        self._foot_twists = {
            foot: _read_only(np.hstack([r[f"{foot}_linear_velocity"], r[f"{foot}_angular_velocity"]]))
            for foot in FOOT_NAMES
        }
        self._foot_accelerations = {
            foot: _read_only(np.hstack([r[f"{foot}_linear_acceleration"], r[f"{foot}_angular_acceleration"]]))
            for foot in FOOT_NAMES
        }
        waist = Rotation.from_quat(r["waist_orientation"])
        rates = np.zeros((self.count, 3))
        if self.count > 1:
            rates[:-1] = (waist[1:] * waist[:-1].inv()).as_rotvec() / self.period  # log3(R_{k+1} R_k^T) / dt
        self._waist_rotations = _read_only(waist.as_matrix())
        self._waist_rates = _read_only(rates)
        self._times = [float(t) for t in reference.time]

    def clamp(self, index: int) -> int:
        return int(min(max(index, 0), self.count - 1))

    def sample(self, index: int) -> ReferenceSample:
        index = self.clamp(index)
        r = self.reference.channels
        feet = {
            foot: FootSample(
                pin.SE3(self._foot_rotations[foot][index], r[f"{foot}_position"][index]),
                self._foot_twists[foot][index],
                self._foot_accelerations[foot][index],
                bool(self.contacts[foot][index]),
            )
            for foot in FOOT_NAMES
        }
        return ReferenceSample(
            index=index,
            time=self._times[index],
            com_position=r["com_position"][index],
            com_velocity=r["com_velocity"][index],
            com_acceleration=r["com_acceleration"][index],
            zmp=r["zmp"][index],
            dcm=r["dcm"][index],
            angular_momentum=r["angular_momentum"][index],
            angular_momentum_rate=r["angular_momentum_rate"][index],
            waist_rotation=self._waist_rotations[index],
            waist_angular_velocity=self._waist_rates[index],
            posture=r["posture"][index],
            feet=feet,
        )
