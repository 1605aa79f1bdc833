"""Read one control sample of a planned ``Reference`` in the form the tasks take.

Foot placements are ``pin.SE3`` built from the stored sole position and
quaternion (xyzw); twists and accelerations are the stored world-aligned
``[linear, angular]`` 6-vectors. The waist angular velocity, not stored, is the
finite difference ``log3(R_{k+1} R_k^T) / dt`` of the stored orientations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from planning.reference import Reference
from robot.talos import FOOT_NAMES


def rotation_from_quaternion(quaternion_xyzw: np.ndarray) -> np.ndarray:
    return pin.Quaternion(np.asarray(quaternion_xyzw, dtype=float)).normalized().matrix()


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


class ReferenceReader:
    def __init__(self, reference: Reference):
        self.reference = reference
        self.count = reference.sample_count
        self.period = reference.period
        self.contacts = {foot: reference.contact(foot) for foot in FOOT_NAMES}

    def clamp(self, index: int) -> int:
        return int(min(max(index, 0), self.count - 1))

    def sample(self, index: int) -> ReferenceSample:
        index = self.clamp(index)
        r = self.reference.channels
        feet = {}
        for foot in FOOT_NAMES:
            placement = pin.SE3(rotation_from_quaternion(r[f"{foot}_orientation"][index]), r[f"{foot}_position"][index])
            twist = np.concatenate([r[f"{foot}_linear_velocity"][index], r[f"{foot}_angular_velocity"][index]])
            acceleration = np.concatenate(
                [r[f"{foot}_linear_acceleration"][index], r[f"{foot}_angular_acceleration"][index]]
            )
            feet[foot] = FootSample(placement, twist, acceleration, bool(self.contacts[foot][index]))
        waist = rotation_from_quaternion(r["waist_orientation"][index])
        following = rotation_from_quaternion(r["waist_orientation"][self.clamp(index + 1)])
        waist_rate = pin.log3(following @ waist.T) / self.period if index + 1 < self.count else np.zeros(3)
        return ReferenceSample(
            index=index,
            time=float(self.reference.time[index]),
            com_position=r["com_position"][index],
            com_velocity=r["com_velocity"][index],
            com_acceleration=r["com_acceleration"][index],
            zmp=r["zmp"][index],
            dcm=r["dcm"][index],
            angular_momentum=r["angular_momentum"][index],
            angular_momentum_rate=r["angular_momentum_rate"][index],
            waist_rotation=waist,
            waist_angular_velocity=waist_rate,
            posture=r["posture"][index],
            feet=feet,
        )
