"""The TALOS robot description shared by every stage (see ``robot.talos``)."""

from robot.talos import (
    FOOT_NAMES,
    FootDescription,
    JointLimits,
    RobotDescription,
    RobotDescriptionError,
    SoleRectangle,
    load_talos,
)

__all__ = [
    "FOOT_NAMES",
    "FootDescription",
    "JointLimits",
    "RobotDescription",
    "RobotDescriptionError",
    "SoleRectangle",
    "load_talos",
]
