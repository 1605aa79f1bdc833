"""The plant's energy balance over a run: what the drives and the ground did against what the robot holds.

With ``E = 1/2 v^T (M(q) + A) v + m g z_c`` (J; M pinocchio's mass matrix, A the drives' reflected
inertia on the joints' diagonal, m the total mass, z_c the CoM height, g from the plant's gravity),

    E(T) - E(0) = W_act + W_contact + W_damping + residual

- ``W_act = sum_k tau_k . (q_j[k+1] - q_j[k])``: the logged ``applied_torques`` (what the drives applied
  over period k, ``sim.plant.joint_drives.APPLIED_TORQUES``) on the joints' motion; exact for a torque held
  over the period;
- ``W_contact = int sum_feet (f . v_o + m . w) dt``: each sole's logged wrench (world axes, at the sole
  frame's origin) on that frame's twist, by the trapezoid rule;
- ``W_damping = -int sum_i b_i qdot_i^2 dt``: the drives' viscous friction (``plant.friction``), trapezoid.

The ``residual`` is what no model accounts for: energy the integrator destroys (positive) or
manufactures (negative), plus the quadrature's error and the contact springs' stored energy (about
0.1 J a sphere under 450 N at 1e6 N/m). It is reported against ``E_m`` (the run's absolute actuator
work, Eq. 10). Plants with terms the log does not carry (Coulomb friction, the hips' springs) are
refused (``MetricError``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pipelines.evaluation.metrics.run_signals import MetricError, applied_torques
from robot.talos import FOOT_NAMES, RobotDescription, load_talos
from sim.actuation.joint_friction import JointFriction
from sim.actuation.modes import joint_group
from sim.actuation.rotor_inertia import RotorInertia
from sim.run_log import RunLog

SOLE_FRAMES = {"left": "left_sole_link", "right": "right_sole_link"}


@dataclass(frozen=True)
class EnergyBalance:
    """The terms of the balance over a run (J)."""

    energy_change: float  # E(T) - E(0)
    actuator_work: float  # W_act
    contact_work: float  # W_contact
    damping_work: float  # W_damping (<= 0)
    absolute_actuator_work: float  # E_m

    @property
    def residual(self) -> float:
        """Work in minus the energy change: > 0 destroyed, < 0 manufactured (J)."""
        return self.actuator_work + self.contact_work + self.damping_work - self.energy_change

    @property
    def relative_residual(self) -> float:
        """The residual over E_m."""
        return self.residual / self.absolute_actuator_work if self.absolute_actuator_work > 0 else float("nan")


def drive_terms(log: RunLog, robot: RobotDescription) -> tuple[np.ndarray, np.ndarray, float]:
    """The log's plant as the balance needs it: armature (32,) kg m^2, viscous coefficients (32,) N m s/rad
    and g (m/s^2), read from ``plant_settings``; refused when a term of that plant is not in the log."""
    settings = log.metadata.get("plant_settings")
    if not isinstance(settings, dict):
        raise MetricError(log, "metadata lacks 'plant_settings' for the energy balance")
    if settings.get("hip_flexibility", {}).get("enabled"):
        raise MetricError(log, "energy balance: the hips' springs are not in the log (plant.hip_flexibility)")
    rotor = RotorInertia(**{k: tuple(v) if isinstance(v, list) else v for k, v in settings["rotor"].items()})
    friction = JointFriction(**{k: tuple(v) if isinstance(v, list) else v for k, v in settings["friction"].items()})
    viscous = np.zeros(robot.n_actuated)
    if friction.enabled:
        groups = [getattr(friction, joint_group(name)) for name in robot.actuated_joint_names]
        if any(coulomb != 0.0 for coulomb, _ in groups):
            raise MetricError(log, "energy balance: Coulomb friction (plant.friction) is not in the log")
        viscous = np.array([b for _, b in groups], dtype=float)
    gravity = float(np.linalg.norm(settings.get("gravity", (0.0, 0.0, -9.81))))
    return rotor.armature(robot), viscous, gravity


def mechanical_energy(robot: RobotDescription, q: np.ndarray, v: np.ndarray, armature: np.ndarray,
                      gravity: float) -> np.ndarray:
    """E per sample (J): kinetic with the drives' inertia plus potential of the CoM."""
    model, data = robot.model, robot.model.createData()
    mass = pin.computeTotalMass(model)
    energy = np.empty(len(q))
    for k in range(len(q)):
        mass_matrix = pin.crba(model, data, q[k])
        kinetic = 0.5 * (v[k] @ mass_matrix @ v[k] + np.sum(armature * v[k, 6:] ** 2))
        energy[k] = kinetic + mass * gravity * pin.centerOfMass(model, data, q[k])[2]
    return energy


def contact_power(robot: RobotDescription, log: RunLog) -> np.ndarray:
    """Sum over the soles of wrench . twist per sample (W)."""
    model, data = robot.model, robot.model.createData()
    frames = [model.getFrameId(SOLE_FRAMES[foot]) for foot in FOOT_NAMES]
    wrenches = [np.asarray(log[f"{foot}_wrench"], dtype=float) for foot in FOOT_NAMES]
    q, v = log["q"], log["v"]
    power = np.zeros(len(q))
    for k in range(len(q)):
        pin.forwardKinematics(model, data, q[k], v[k])
        for frame, wrench in zip(frames, wrenches):
            twist = pin.getFrameVelocity(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
            power[k] += wrench[k, :3] @ twist.linear + wrench[k, 3:] @ twist.angular
    return power


def energy_balance(log: RunLog, robot: RobotDescription | None = None) -> EnergyBalance:
    """The balance of a run log (every period up to its last row)."""
    robot = robot or load_talos()
    armature, viscous, gravity = drive_terms(log, robot)
    q, v, time = np.asarray(log["q"]), np.asarray(log["v"]), np.asarray(log.time)
    torques = applied_torques(log)[:-1]  # period k's, from row k to k + 1; the last row starts no period
    joint_steps = np.diff(q[:, 7:], axis=0)
    actuator = float(np.sum(torques * joint_steps))
    absolute = float(np.sum(np.abs(torques * joint_steps)))
    durations = np.diff(time)

    def trapezoid(power: np.ndarray) -> float:
        return float(np.sum(0.5 * (power[1:] + power[:-1]) * durations))

    contact = trapezoid(contact_power(robot, log))
    damping = trapezoid(-np.sum(viscous * v[:, 6:] ** 2, axis=1))
    energy = mechanical_energy(robot, q[[0, -1]], v[[0, -1]], armature, gravity)
    return EnergyBalance(float(energy[1] - energy[0]), actuator, contact, damping, absolute)


def main(argv: list[str] | None = None) -> int:
    """``python -m pipelines.evaluation.metrics.energy_balance LOG.npz...``: one line per run log."""
    import argparse
    from pathlib import Path

    from sim.run_log import RunLogError, load_run_log

    parser = argparse.ArgumentParser(prog="python -m pipelines.evaluation.metrics.energy_balance")
    parser.add_argument("logs", nargs="+", type=Path, help="run logs (.npz)")
    arguments = parser.parse_args(argv)
    robot, failed = load_talos(), 0
    for path in arguments.logs:
        try:
            log = load_run_log(path)  # its errors name the file
            b = energy_balance(log, robot)
        except (OSError, RunLogError) as error:
            print(error)
            failed += 1
            continue
        except MetricError as error:
            print(f"{path}: {error}")
            failed += 1
            continue
        print(f"{path}: {log.metadata.get('status')}; E(T) - E(0) {b.energy_change:.1f} J = actuators "
              f"{b.actuator_work:.1f} + contact {b.contact_work:.1f} + damping {b.damping_work:.1f} - residual "
              f"{b.residual:.1f} J ({100 * b.relative_residual:+.2f} % of E_m {b.absolute_actuator_work:.1f} J)")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
