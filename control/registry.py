"""Controllers by name: ``CONTROLLERS[name](robot, **options) -> Controller``.

Each factory takes the robot description and keyword options (``mode`` where
the controller exists in both actuation modes) and returns an object following
``control.command.Controller``. The pipeline (``talos-wbc simulate``) and the
benchmarks look controllers up here.
"""

from __future__ import annotations

from typing import Callable

from control.standing_controller import StandingController, StandingSettings
from robot.talos import RobotDescription


class UnknownControllerError(KeyError):
    """No controller of that name is registered."""

    def __str__(self) -> str:
        return f"unknown controller {self.args[0]!r}; known: {sorted(CONTROLLERS)}"


def _standing(robot: RobotDescription, mode: str = "position", **settings) -> StandingController:
    return StandingController(robot, mode=mode, settings=StandingSettings(**settings))


CONTROLLERS: dict[str, Callable[..., object]] = {
    "stand": _standing,
}


def make_controller(name: str, robot: RobotDescription, **options):
    """Build the controller registered as ``name``."""
    if name not in CONTROLLERS:
        raise UnknownControllerError(name)
    return CONTROLLERS[name](robot, **options)
