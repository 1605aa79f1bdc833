"""The constant standing reference: valid, static, ZMP under the CoM."""

import numpy as np
import pinocchio as pin
import pytest

from robot import load_talos
from sim.standing_reference import standing_reference
from sim.standing_stance import flat_ground_stance, incline_stance, step_stance


@pytest.fixture(scope="module")
def robot():
    return load_talos()


def test_standing_reference_holds_the_configuration(robot):
    q = flat_ground_stance(robot).q
    reference = standing_reference(robot, q, 0.5, 1e-3)
    assert reference.sample_count == 501 and reference.period == pytest.approx(1e-3)
    np.testing.assert_allclose(reference.configuration(250), q, atol=1e-15)
    com = pin.centerOfMass(robot.model, robot.model.createData(), q)
    np.testing.assert_allclose(reference.com_position[-1], com, atol=1e-15)
    np.testing.assert_allclose(reference.zmp[0], [com[0], com[1], 0.0], atol=1e-12)
    assert np.all(reference.contact("left")) and np.all(reference.contact("right"))
    assert reference.metadata["omega"] == pytest.approx(np.sqrt(9.81 / com[2]))
    reference.validate()


def test_invalid_durations_are_refused(robot):
    with pytest.raises(ValueError, match="positive duration"):
        standing_reference(robot, robot.half_sitting, 0.0)


@pytest.mark.parametrize("builder", [flat_ground_stance, incline_stance, step_stance])
def test_stances_put_both_soles_on_their_surfaces(robot, builder):
    stance = builder(robot)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, stance.q)
    for foot in ("left", "right"):
        placement = data.oMf[robot.feet[foot].sole_frame_id]
        corners = robot.sole.corners @ placement.rotation.T + placement.translation
        on = [s for s in stance.surfaces if all(abs(s.normal @ c - s.offset) < 1e-6 and s.contains(c) for c in corners)]
        assert on, f"{foot} sole is on no surface of {stance.name}"
        np.testing.assert_allclose(placement.rotation[:, 2], on[0].normal, atol=1e-6)
