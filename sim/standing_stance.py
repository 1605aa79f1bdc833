"""Standing configurations and terrains for simulator tests without a planned reference.

- flat ground: half-sitting with the free-flyer height set so that both soles
  lie on z = 0 (exact: the half-sitting soles are horizontal and level);
- an incline of ``angle`` rad rising along +x, both soles on it, facing uphill;
- one foot on a step of ``height`` m, the other on the ground.

The inclined and stepped stances come from the whole-body IK
(``planning.whole_body_ik``): soles on the surfaces (hard), CoM above the
midpoint of the soles at half-sitting's CoM height over their mean height
(hard), waist upright (soft), half-sitting posture (soft).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from planning.scenario import Scenario
from planning.terrain import Surface, box_surface, rotation_rpy
from planning.whole_body_ik import solve_inverse_kinematics
from robot.talos import FOOT_NAMES, RobotDescription

FEET_HALF_WIDTH = 0.085  # m, half the lateral distance between the soles (as the scenarios)
GROUND_HALF_SIZE = 2.0  # m
DEFAULT_FRICTION = 0.8


@dataclass(frozen=True)
class Stance:
    """A standing test case: its terrain and the initial configuration."""

    name: str
    surfaces: tuple[Surface, ...]
    q: np.ndarray

    def scenario(self) -> Scenario:
        """A scenario holding only this terrain (no footsteps), for the closed-loop runner."""
        return Scenario(
            name=self.name,
            description=f"standing test terrain {self.name}",
            path=Path(f"<{self.name}>"),
            sha256="",
            surfaces=self.surfaces,
            start={},
            steps=(),
            timing=None,
            planner="standing",
            planner_settings=None,
        )


def flat_ground(friction: float = DEFAULT_FRICTION) -> Surface:
    h = GROUND_HALF_SIZE
    vertices = np.array([[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]])
    return Surface(name="ground", vertices=vertices, friction=friction)


def _sole_heights(robot: RobotDescription, q: np.ndarray) -> dict[str, float]:
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return {foot: float(data.oMf[robot.feet[foot].sole_frame_id].translation[2]) for foot in FOOT_NAMES}


def flat_ground_stance(robot: RobotDescription, friction: float = DEFAULT_FRICTION) -> Stance:
    """Half-sitting on z = 0."""
    q = robot.half_sitting.copy()
    heights = _sole_heights(robot, q)
    q[2] -= np.mean(list(heights.values()))
    return Stance(name="flat", surfaces=(flat_ground(friction),), q=q)


def _stance_by_ik(robot: RobotDescription, foot_poses: dict[str, np.ndarray]) -> np.ndarray:
    flat = flat_ground_stance(robot).q
    data = robot.model.createData()
    com_height = pin.centerOfMass(robot.model, data, flat)[2]
    middle = np.mean([pose[:3, 3] for pose in foot_poses.values()], axis=0)
    com = np.array([middle[0], middle[1], middle[2] + com_height])
    initial = flat.copy()
    initial[:3] += middle
    return solve_inverse_kinematics(robot, initial, foot_poses, com=com, waist_rotation=np.eye(3))


def incline_stance(robot: RobotDescription, angle: float = np.radians(12.0), friction: float = DEFAULT_FRICTION) -> Stance:
    """Both soles on a plane through the origin rising by ``angle`` along +x."""
    h = GROUND_HALF_SIZE
    rotation = rotation_rpy(0.0, -angle, 0.0)
    corners = np.array([[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]]) @ rotation.T
    incline = Surface(name="incline", vertices=corners, friction=friction)
    poses = {foot: incline.sole_pose(0.0, side * FEET_HALF_WIDTH, 0.0) for foot, side in (("left", 1), ("right", -1))}
    return Stance(name="incline", surfaces=(incline,), q=_stance_by_ik(robot, poses))


def step_stance(robot: RobotDescription, height: float = 0.10, friction: float = DEFAULT_FRICTION) -> Stance:
    """Left sole on a box of top height ``height``, right sole on the ground."""
    ground = flat_ground(friction)
    step = box_surface(
        name="step",
        # The box starts at y = 0, clear of the right sole's spheres by > 1 cm.
        top_centre=np.array([0.0, 0.11, height]),
        size=np.array([0.40, 0.22, height]),
        roll=0.0,
        pitch=0.0,
        yaw=0.0,
        friction=friction,
    )
    poses = {"left": step.sole_pose(0.0, FEET_HALF_WIDTH, 0.0), "right": ground.sole_pose(0.0, -FEET_HALF_WIDTH, 0.0)}
    return Stance(name="step", surfaces=(ground, step), q=_stance_by_ik(robot, poses))
