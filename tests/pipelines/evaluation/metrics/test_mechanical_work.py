"""Eq. 10 on constant and signed power profiles."""

import numpy as np
import pytest

from pipelines.evaluation.metrics import MetricError, mechanical_work
from robot.constants import GRAVITY


def walking_com(log, distance):
    com = log["com_reference"].copy()
    com[:, 0] = np.linspace(0.0, distance, len(log.time))
    com[:, 1] = 0.03 * np.sin(3.0 * log.time)  # lateral sway does not add to D
    com[-1, 1] = 0.0
    return com


def test_constant_torque_and_speed_give_the_closed_form_work_and_costs(synthetic_run_log):
    duration, torque, speed = 2.0, 30.0, 0.5
    log = synthetic_run_log(duration)
    count = len(log.time)
    signs = np.where(np.arange(32) % 2 == 0, 1.0, -1.0)  # half the joints brake
    log.channels["applied_torques"] = np.tile(torque * signs, (count, 1))
    velocity = np.zeros((count, 38))
    velocity[:, :6] = 7.0  # the free-flyer's twist carries no actuator work
    velocity[:, 6:] = speed
    log.channels["v"] = velocity
    log.channels["com"] = walking_com(log, 1.2)
    work = mechanical_work(log)
    assert work.mechanical_work == pytest.approx(32 * torque * speed * duration, rel=1e-12)
    assert work.positive_mechanical_work == pytest.approx(16 * torque * speed * duration, rel=1e-12)
    assert work.distance == pytest.approx(1.2)
    assert work.energetic_cost_of_transport == pytest.approx(960.0 / (90.27 * GRAVITY * 1.2))
    assert work.mechanical_cost_of_transport == pytest.approx(480.0 / (90.27 * GRAVITY * 1.2))


def test_signed_power_positive_part_is_half_the_absolute_work(synthetic_run_log):
    # tau constant, omega = A sin(2 pi t): |p| integrates to 2 tau A / pi per second, its positive part to half.
    duration, torque, amplitude = 3.0, 12.0, 0.8
    log = synthetic_run_log(duration)
    count = len(log.time)
    torques = np.zeros((count, 32))
    torques[:, 3] = torque
    velocity = np.zeros((count, 38))
    velocity[:, 6 + 3] = amplitude * np.sin(2 * np.pi * log.time)
    log.channels["applied_torques"] = torques
    log.channels["v"] = velocity
    work = mechanical_work(log, mass=100.0)
    assert work.mechanical_work == pytest.approx(duration * 2 * torque * amplitude / np.pi, rel=1e-4)
    assert work.positive_mechanical_work == pytest.approx(duration * torque * amplitude / np.pi, rel=1e-4)
    # A robot that did not move has no cost of transport.
    assert work.distance == pytest.approx(0.0)
    assert work.energetic_cost_of_transport is None


def test_zero_order_hold_torque_is_integrated_exactly(synthetic_run_log):
    log = synthetic_run_log(1.0)
    count = len(log.time)
    torques = np.zeros((count, 32))
    torques[: count // 2, 0] = 10.0  # 10 N m during the first 0.5 s, then 0
    velocity = np.zeros((count, 38))
    velocity[:, 6] = 2.0
    log.channels["applied_torques"], log.channels["v"] = torques, velocity
    assert mechanical_work(log).mechanical_work == pytest.approx(10.0 * 2.0 * 0.5, rel=1e-12)


def test_missing_mass_and_non_finite_torque_are_domain_errors(synthetic_run_log):
    log = synthetic_run_log(0.5, scenario="platforms")
    del log.metadata["mass"]
    with pytest.raises(MetricError, match="platforms/ik: metadata lacks 'mass'"):
        mechanical_work(log)
    log.channels["applied_torques"][10, 4] = np.nan
    with pytest.raises(MetricError, match="non-finite"):
        mechanical_work(log, mass=90.0)


def test_the_final_sample_may_have_no_torque_but_an_earlier_nan_names_its_time(synthetic_run_log):
    log = synthetic_run_log(0.5)
    log.channels["applied_torques"][-1] = np.nan  # no command after the run's end
    assert mechanical_work(log).mechanical_work == 0.0
    log.channels["applied_torques"][250, 0] = np.inf
    with pytest.raises(MetricError, match="t = 0.250 s"):
        mechanical_work(log)


def test_lifting_a_load_is_positive_work_and_lowering_another_is_braking(synthetic_run_log):
    # Joint 0 lifts 10 kg on a 0.5 m lever from horizontal to vertical (h = 0.5 m) and holds it; joint 1
    # lowers 4 kg through the same height. Quasi-static torque m g l cos(theta): the motor's positive work
    # is the lifted load's m g h, the braking work the lowered one's, and E_m their sum.
    duration, lever = 2.0, 0.5
    log = synthetic_run_log(duration)
    t = log.time
    progress = np.clip(t / 1.0, 0.0, 1.0)  # the lift over the first second, then held
    theta = 0.5 * np.pi * (3 * progress**2 - 2 * progress**3)  # smooth start and stop
    rate = 0.5 * np.pi * (6 * progress - 6 * progress**2) * (t <= 1.0)
    torques, velocity = np.zeros((len(t), 32)), np.zeros((len(t), 38))
    lifted, lowered = 10.0, 4.0  # kg
    torques[:, 0], velocity[:, 6] = lifted * GRAVITY * lever * np.cos(theta), rate
    torques[:, 1], velocity[:, 7] = lowered * GRAVITY * lever * np.cos(np.pi / 2 - theta), -rate
    log.channels["applied_torques"], log.channels["v"] = torques, velocity
    work = mechanical_work(log, mass=90.0)
    height = lever  # sin(pi/2) - sin(0)
    assert work.positive_mechanical_work == pytest.approx(lifted * GRAVITY * height, rel=2e-3)
    assert work.mechanical_work == pytest.approx((lifted + lowered) * GRAVITY * height, rel=2e-3)
