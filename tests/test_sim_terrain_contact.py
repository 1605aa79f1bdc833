"""Sole spheres and the static contact penetration."""

import numpy as np
import pytest

from robot import load_talos
from sim.terrain_contact import ContactParameters, sole_sphere_points, static_penetration


def test_spheres_sit_on_the_sole_rectangle_border():
    robot = load_talos()
    corners = sole_sphere_points(robot, ContactParameters())
    np.testing.assert_allclose(np.sort(corners, axis=0), np.sort(robot.sole.corners, axis=0), atol=1e-15)
    more = sole_sphere_points(robot, ContactParameters(spheres_per_edge=3))
    assert len(more) == 8 and np.all(more[:, 2] == 0.0)


def test_static_penetration_balances_the_weight():
    robot = load_talos()
    parameters = ContactParameters()
    depth = static_penetration(robot, parameters, 2)
    stiffness = 1.0 / (1.0 / parameters.sphere_stiffness + 1.0 / parameters.terrain_stiffness)
    assert 8 * stiffness * depth == pytest.approx(robot.mass * 9.81, rel=1e-12)
    assert static_penetration(robot, parameters, 0) == 0.0


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match="sphere_radius"):
        ContactParameters(sphere_radius=0.0)
