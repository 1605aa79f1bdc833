"""Foot damping: the sole turns so that its loaded edge rises, at the closed-form rate, and leaks back."""

import numpy as np
import pinocchio as pin
import pytest

from control.foot_damping import FootDamping, FootDampingGains
from control.reference_sample import FootSample, ReferenceSample
from robot import load_talos

PERIOD = 0.001
WEIGHT = 880.0  # N


def sample_with(left_contact: bool, right_contact: bool) -> ReferenceSample:
    feet = {}
    for foot, y, contact in (("left", 0.085, left_contact), ("right", -0.085, right_contact)):
        placement = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, 0.3), np.array([0.2, y, 0.0]))
        feet[foot] = FootSample(placement, np.zeros(6), np.zeros(6), contact)
    zeros = np.zeros(3)
    return ReferenceSample(0, 0.0, zeros, zeros, zeros, zeros, zeros, zeros, zeros, np.eye(3), zeros, np.zeros(32), feet)


def wrench_at(placement: pin.SE3, cop_in_sole: np.ndarray, normal_force: float) -> np.ndarray:
    """World wrench at the sole origin of a vertical force applied at a sole-frame point."""
    force = placement.rotation @ np.array([0.0, 0.0, normal_force])
    lever = placement.rotation @ cop_in_sole
    return np.concatenate([force, np.cross(lever, force)])


def test_a_cop_off_the_desired_zmp_turns_the_stance_sole_at_the_closed_form_rate():
    robot = load_talos()
    gains = FootDampingGains(admittance=0.004, leak_time=1.0)
    damping = FootDamping(gains, robot.sole, PERIOD)
    sample = sample_with(True, False)
    left = sample.feet["left"].placement
    desired_local = np.array([0.01, 0.0, 0.0])
    desired_zmp = left.act(desired_local)
    cop = np.array([0.01, 0.04, 0.0])  # 4 cm toward the sole's +y edge
    wrenches = {"left": wrench_at(left, cop, WEIGHT), "right": np.zeros(6)}
    soles = damping.step(sample, wrenches, desired_zmp)
    expected = np.array([gains.admittance * WEIGHT * 0.04 * PERIOD, 0.0, 0.0])
    np.testing.assert_allclose(damping.angles["left"], expected, rtol=1e-12, atol=1e-15)
    # The +y edge rises: positive roll about the sole's own x axis.
    turned = soles["left"]
    edge = turned.act(np.array([0.0, 0.06, 0.0]))
    assert edge[2] > left.translation[2]
    np.testing.assert_allclose(turned.rotation, left.rotation @ pin.exp3(expected), atol=1e-14)
    # The swinging foot keeps its planned placement relative to the turned stance sole (the ground
    # holds the stance sole flat, so the robot turns back about it and the swing lands as planned).
    relative_commanded = soles["left"].actInv(soles["right"])
    relative_planned = left.actInv(sample.feet["right"].placement)
    np.testing.assert_allclose(relative_commanded.homogeneous, relative_planned.homogeneous, atol=1e-14)


def test_a_cop_toward_the_toe_lifts_the_toe():
    robot = load_talos()
    damping = FootDamping(FootDampingGains(admittance=0.004), robot.sole, PERIOD)
    sample = sample_with(True, False)
    left = sample.feet["left"].placement
    wrenches = {"left": wrench_at(left, np.array([0.06, 0.0, 0.0]), WEIGHT), "right": np.zeros(6)}
    soles = damping.step(sample, wrenches, left.act(np.zeros(3)))
    toe = soles["left"].act(np.array([0.1, 0.0, 0.0]))
    assert damping.angles["left"][1] == pytest.approx(-0.004 * WEIGHT * 0.06 * PERIOD, rel=1e-12)
    assert toe[2] > left.translation[2]


def test_double_support_aims_at_the_sole_centre_and_unloaded_feet_leak_back():
    robot = load_talos()
    gains = FootDampingGains(admittance=0.004, leak_time=0.5, swing_leak_time=0.2)
    damping = FootDamping(gains, robot.sole, PERIOD)
    sample = sample_with(True, True)
    centre = damping.centre
    wrenches = {foot: wrench_at(sample.feet[foot].placement, centre, WEIGHT / 2) for foot in ("left", "right")}
    damping.step(sample, wrenches, np.array([5.0, 5.0, 0.0]))  # z* is ignored in double support
    np.testing.assert_allclose(damping.angles["left"], 0.0, atol=1e-15)
    damping.angles["right"] = np.array([0.02, -0.01, 0.0])
    swing = sample_with(True, False)
    damping.step(swing, {"left": wrenches["left"], "right": np.zeros(6)}, swing.feet["left"].placement.translation)
    np.testing.assert_allclose(damping.angles["right"], np.array([0.02, -0.01, 0.0]) * (1 - PERIOD / 0.2), rtol=1e-12)
    # Planned in contact but unloaded: the slower stance leak.
    damping.angles["left"] = np.array([0.02, -0.01, 0.0])
    damping.step(swing, {"left": np.zeros(6), "right": np.zeros(6)}, swing.feet["left"].placement.translation)
    np.testing.assert_allclose(damping.angles["left"], np.array([0.02, -0.01, 0.0]) * (1 - PERIOD / 0.5), rtol=1e-12)


def test_the_angle_is_clipped_and_the_desired_cop_stays_inside_the_sole():
    robot = load_talos()
    gains = FootDampingGains(admittance=10.0, maximum_angle=0.1, margin=0.01)
    damping = FootDamping(gains, robot.sole, PERIOD)
    sample = sample_with(True, False)
    left = sample.feet["left"].placement
    far = left.act(np.array([1.0, -1.0, 0.0]))
    cop = damping.desired_cop(left, far, single_support=True)
    np.testing.assert_allclose(cop, [robot.sole.x_max - 0.01, robot.sole.y_min + 0.01, 0.0], atol=1e-12)
    wrenches = {"left": wrench_at(left, np.array([0.0, 0.06, 0.0]), WEIGHT), "right": np.zeros(6)}
    for _ in range(100):
        damping.step(sample, wrenches, left.translation)
    assert damping.angles["left"][0] == pytest.approx(0.1)
