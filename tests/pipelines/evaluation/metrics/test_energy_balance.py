"""The plant's energy balance: a free fall in closed form, and the walk's first step on `ideal` and `paper`."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from pipelines.evaluation.metrics import MetricError
from pipelines.evaluation.metrics.energy_balance import energy_balance
from planning.settings_digest import plain
from robot.talos import load_talos
from sim.plant.talos_plant import PlantSettings

TOLERANCE = 0.01  # |residual| / E_m on a simulated run: quadrature and the contact springs' stored energy


@pytest.fixture(scope="module")
def robot():
    return load_talos()


def _falling(synthetic_run_log, robot, settings: PlantSettings):
    """The robot in free fall from rest for 0.5 s, turning about z at a constant rate, no torque, no contact."""
    log = synthetic_run_log(0.5)
    t = log.time
    spin = 0.7  # rad/s about the world vertical (the base frame's z stays vertical)
    log.channels["q"][:, 2] = 1.02 - 0.5 * 9.81 * t**2
    log.channels["q"][:, 3:7] = [pin.Quaternion(pin.exp3(np.array([0.0, 0.0, spin * s]))).coeffs() for s in t]
    log.channels["v"][:, 2] = -9.81 * t  # base frame linear velocity: z is the world's
    log.channels["v"][:, 5] = spin
    log.channels["left_wrench"][:] = 0.0
    log.channels["right_wrench"][:] = 0.0
    log.metadata["plant_settings"] = plain(settings)
    return log


def test_a_free_fall_keeps_its_energy_and_a_spin_adds_its_closed_form(synthetic_run_log, robot):
    log = _falling(synthetic_run_log, robot, PlantSettings())
    balance = energy_balance(log, robot)
    # the fall trades m g h for 1/2 m v^2; the constant spin keeps 1/2 w^T I_zz w at both ends
    assert balance.energy_change == pytest.approx(0.0, abs=1e-6)
    assert balance.actuator_work == balance.contact_work == balance.damping_work == 0.0
    # a joint driven at constant torque and rate: W = tau * dq exactly, and nothing holds it: residual = W
    log.channels["applied_torques"][:, 0] = 10.0
    log.channels["q"][:, 7] = 0.2 * log.time
    log.channels["v"][:, 6] = 0.2
    balance = energy_balance(log, robot)
    assert balance.actuator_work == pytest.approx(10.0 * 0.2 * 0.5, rel=1e-9)


def test_viscous_drives_dissipate_b_qdot_squared(synthetic_run_log, robot):
    from sim.profiles import URDF_DAMPING

    log = _falling(synthetic_run_log, robot, PlantSettings(friction=URDF_DAMPING))
    arm = robot.actuated_joint_names.index("arm_left_1_joint")
    log.channels["v"][:, 6 + arm] = 0.5  # rad/s; the arms' viscous coefficient is 1.0 N m s/rad
    log.channels["q"][:, 7 + arm] = 0.5 * log.time
    balance = energy_balance(log, robot)
    assert balance.damping_work == pytest.approx(-1.0 * 0.5**2 * 0.5, rel=1e-9)


def test_plants_with_terms_outside_the_log_are_refused(synthetic_run_log, robot):
    from sim.actuation.hip_flexibility import HipFlexibility
    from sim.actuation.joint_friction import JointFriction

    for settings, name in ((PlantSettings(hip_flexibility=HipFlexibility(enabled=True)), "hip_flexibility"),
                           (PlantSettings(friction=JointFriction(enabled=True)), "Coulomb")):
        log = _falling(synthetic_run_log, robot, settings)
        with pytest.raises(MetricError, match=name):
            energy_balance(log, robot)


@pytest.mark.slow
@pytest.mark.parametrize("profile, controller", [("ideal", "ik"), ("ideal", "tsid-torque"), ("paper", "ik")])
def test_the_plant_neither_makes_nor_destroys_energy_through_the_first_step(robot, profile, controller):
    from pipelines.runs.simulation import simulate

    log = simulate("walk20", controller, duration=3.0, progress=False, profile=profile)  # lift-off at 2.0 s
    balance = energy_balance(log, robot)
    assert balance.absolute_actuator_work > 20.0  # the drives did work: the check is not of a robot at rest
    assert abs(balance.relative_residual) < TOLERANCE, dataclasses.asdict(balance)
    if (profile, controller) == ("ideal", "ik"):
        # The continuous servo's period-start PD (its command) is not what it applied: with it the
        # balance misses by far more than the tolerance, which is what the logged torque corrects.
        start = dataclasses.replace(log, channels={**log.channels, "applied_torques": log["commanded_torques"]})
        assert energy_balance(start, robot).relative_residual > 10 * TOLERANCE


def test_the_command_prints_one_line_per_log_and_fails_on_an_unreadable_one(synthetic_run_log, robot, tmp_path,
                                                                             capsys):
    from pipelines.evaluation.metrics.energy_balance import main

    log = _falling(synthetic_run_log, robot, PlantSettings())
    path = tmp_path / "fall.npz"
    log.save(path)
    assert main([str(path)]) == 0
    assert "residual" in capsys.readouterr().out
    assert main([str(path), str(tmp_path / "missing.npz")]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 2 and "missing.npz" in lines[1]
