"""The joints' drives on the Exudyn tree: what each joint applies over one control period (N m).

The tree's joint PD gives every coordinate the force

    f = K (q_offset - q) + D (v_offset - v) + f_held

with K (N m/rad), D (N m s/rad) and the offsets set once per period. Per joint:

- position mode, continuous servo: ``tau = kp (q_ref - q) + kd (v_ref - v) + tau_ff``,
  integrated exactly by the tree's PD; commanded past the effort limit, the servo keeps
  its PD shape scaled down to the limit (K, D and tau_ff times ``limit / |tau|``);
- position mode, discrete PID (``sim.actuation.joint_servo``): its saturated torque, held;
- torque mode: the commanded torque saturated at the limit, held, or through the torque
  loop (``sim.actuation.torque_loop``);
- joint friction (``sim.actuation.joint_friction``), linearised at the period's start as a
  damping D_f and a held torque: ``D (v_t - v) - D_f v = (D + D_f) (v_o - v)`` with
  ``v_o = D v_t / (D + D_f)``.

What a continuous servo applied over a period is its PD at the period's end, with the period's
offsets (``realised_torques``): the tree integrates it implicitly, and the work of that torque on the
joints' motion closes the energy balance of the plant (``pipelines.evaluation.metrics.energy_balance``);
the period-start value the servo is computed from is the command's. Held torques are what they are.

The hip springs' stiffness and damping (``sim.plant.plant_builders.HipSprings``) stay on the
deflection coordinates; the joints act on their drive sides. Without PID, torque loop and
friction the ideal path sets only what changed since the last period.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from control.command import Command
from control.measurement import MeasuredState
from robot.talos import RobotDescription
from sim.actuation.joint_friction import linearised_friction
from sim.actuation.joint_servo import DiscretePID
from sim.actuation.modes import saturate
from sim.actuation.torque_loop import TorqueLoopFilter
from sim.plant.exudyn_module import exu
from sim.plant.plant_builders import HipSprings
from sim.plant.plant_settings import PlantError


# What a run log's ``applied_torques`` hold (its metadata says so)
APPLIED_TORQUES = "per control period: the held torque, or a continuous servo's PD at the period's end"


@dataclass
class Actuation:
    """What the actuators do over one control period (N m, v[6:] order)."""

    commanded: np.ndarray
    applied: np.ndarray
    saturated: np.ndarray


class JointDrives:
    """The 32 joints' actuators of one actuation mode, acting through the tree's joint PD and force vectors."""

    def __init__(
        self,
        robot: RobotDescription,
        mode: str,
        mbs: exu.MainSystem,
        object_index: object,
        servo_gains: tuple[np.ndarray, np.ndarray],
        effort_limits: np.ndarray,
        joints: slice | np.ndarray,
        springs: HipSprings,
        pid: DiscretePID | None,
        torque_loop: TorqueLoopFilter | None,
        friction: tuple[np.ndarray, np.ndarray] | None,
        friction_smoothing: float,
    ):
        self.robot = robot
        self.mode = mode
        self.mbs = mbs
        self.object_index = object_index  # the ObjectKinematicTree
        self.kp, self.kd = servo_gains  # N m/rad, N m s/rad (32,)
        self.effort_limits = effort_limits  # N m (32,)
        self.joints = joints  # the joints' tree coordinates, v[6:] order
        self.springs = springs
        self.pid = pid
        self.torque_loop = torque_loop
        self.friction = friction  # Coulomb (N m) and viscous (N m s/rad) coefficients
        self.friction_smoothing = friction_smoothing  # rad/s
        self.ideal = pid is None and torque_loop is None and friction is None
        size = springs.stiffness.size
        self.size = size
        # What the tree's joint PD and forces were last set to (the ideal path).
        self.gains_pattern: np.ndarray | None = None
        self.gains_full = False  # position mode with every servo at its own gains
        self.joint_force = np.zeros(size)
        self.position_offset = np.zeros(size)
        self.velocity_offset = np.zeros(size)
        # The continuous servo of the current period (stiffness, damping, angle and rate offsets, held torque);
        # None when the joints' torques are held (discrete PID, torque mode)
        self.servo_period: tuple[np.ndarray, ...] | None = None
        self.set_gains(np.ones(robot.n_actuated))

    def set_gains(self, scale: np.ndarray) -> None:
        """Built-in PD scaled per joint in position mode (1 = the servo's gains), none in torque mode."""
        pattern = scale if self.mode == "position" else np.zeros_like(scale)
        if self.gains_pattern is not None and np.array_equal(pattern, self.gains_pattern):
            return
        self.gains_pattern = pattern.copy()
        self.gains_full = self.mode == "position" and bool(np.all(pattern == 1.0))
        kp = self.springs.stiffness.copy()
        kd = self.springs.damping.copy()
        kp[self.joints] = pattern * self.kp
        kd[self.joints] = pattern * self.kd
        self.mbs.SetObjectParameter(self.object_index, "jointPControlVector", kp)
        self.mbs.SetObjectParameter(self.object_index, "jointDControlVector", kd)

    def apply(self, command: Command, state: MeasuredState) -> Actuation:
        """Set the drives for the coming control period; ``state`` as the encoders read it."""
        if not self.ideal:
            return self._apply_models(command, state)
        n = self.robot.n_actuated
        if self.mode == "position":
            positions = _vector(command.joint_positions, n, "joint_positions", state.time)
            velocities = _vector(command.joint_velocities, n, "joint_velocities", state.time, default=0.0)
            feedforward = _vector(command.joint_torques, n, "joint_torques", state.time, default=0.0)
            commanded = (
                self.kp * (positions - state.q[self.robot.actuated_q])
                + self.kd * (velocities - state.v[self.robot.actuated_v])
                + feedforward
            )
            applied, saturated = saturate(commanded, self.effort_limits)
            # A saturated servo keeps its PD shape scaled down to the limit (a held limit torque made ankles chatter).
            if saturated.any():
                scale = np.where(saturated, self.effort_limits / np.maximum(np.abs(commanded), 1e-300), 1.0)
                self.set_gains(scale)
                self.joint_force[self.joints] = scale * feedforward
            else:  # the usual period: full gains, no comparison of 32 scales
                if not self.gains_full:
                    self.set_gains(np.ones(n))
                self.joint_force[self.joints] = feedforward
            self.position_offset[self.joints] = positions
            self.velocity_offset[self.joints] = velocities
            pattern = self.gains_pattern if self.gains_pattern is not None else np.ones(n)
            self.servo_period = (pattern * self.kp, pattern * self.kd, positions, velocities,
                                 self.joint_force[self.joints].copy())
            self.mbs.SetObjectParameter(self.object_index, "jointPositionOffsetVector", self.position_offset)
            self.mbs.SetObjectParameter(self.object_index, "jointVelocityOffsetVector", self.velocity_offset)
        else:
            commanded = _vector(command.joint_torques, n, "joint_torques", state.time)
            applied, saturated = saturate(commanded, self.effort_limits)
            self.joint_force[self.joints] = applied
            self.servo_period = None
        self.mbs.SetObjectParameter(self.object_index, "jointForceVector", self.joint_force)
        return Actuation(commanded=commanded, applied=applied, saturated=saturated)

    def _apply_models(self, command: Command, state: MeasuredState) -> Actuation:
        """The actuation with the discrete PID, the torque loop or joint friction (``sim.actuation``).

        The tree's joint PD carries, per joint, the continuous servo's stiffness and damping (if that
        servo is used) plus the linearised friction's damping D_f; its force vector the held torques.
        """
        n = self.robot.n_actuated
        self.servo_period = None
        stiffness = np.zeros(n)
        damping = np.zeros(n)
        target_rate = np.zeros(n)  # rad/s, the damping's reference rate before friction joins it
        position_offset = np.zeros(n)
        if self.mode == "position":
            positions = _vector(command.joint_positions, n, "joint_positions", state.time)
            velocities = _vector(command.joint_velocities, n, "joint_velocities", state.time, default=0.0)
            feedforward = _vector(command.joint_torques, n, "joint_torques", state.time, default=0.0)
            if self.pid is not None:
                angles = state.q[self.robot.actuated_q]
                commanded, applied = self.pid.step(positions - angles, feedforward, angles)
                saturated = np.abs(commanded) > self.effort_limits
                force = applied.copy()
            else:  # the continuous servo, scaled at saturation as in the ideal path
                commanded = (
                    self.kp * (positions - state.q[self.robot.actuated_q])
                    + self.kd * (velocities - state.v[self.robot.actuated_v])
                    + feedforward
                )
                applied, saturated = saturate(commanded, self.effort_limits)
                scale = np.where(saturated, self.effort_limits / np.maximum(np.abs(commanded), 1e-300), 1.0)
                stiffness, damping, force = scale * self.kp, scale * self.kd, scale * feedforward
                position_offset, target_rate = positions, velocities
                self.servo_period = (stiffness, damping, positions, velocities, force.copy())
        else:
            commanded = _vector(command.joint_torques, n, "joint_torques", state.time)
            limited, saturated = saturate(commanded, self.effort_limits)
            applied = limited if self.torque_loop is None else self.torque_loop.step(limited)
            force = applied.copy()
        velocity_offset = target_rate
        if self.friction is not None:
            coulomb, viscous = self.friction
            friction_damping, held = linearised_friction(
                state.v[self.robot.actuated_v], coulomb, viscous, self.friction_smoothing
            )
            total = damping + friction_damping
            # D (v_t - v) - D_f v = (D + D_f) (v_o - v) with v_o = D v_t / (D + D_f)
            velocity_offset = np.divide(damping * target_rate, total, out=np.zeros(n), where=total > 0.0)
            damping = total
            force = force + held
        full = self.springs.stiffness.copy()
        object_index = self.object_index
        full[self.joints] = stiffness
        self.mbs.SetObjectParameter(object_index, "jointPControlVector", full.copy())
        full = self.springs.damping.copy()
        full[self.joints] = damping
        self.mbs.SetObjectParameter(object_index, "jointDControlVector", full.copy())
        full = np.zeros(self.size)
        full[self.joints] = position_offset
        self.mbs.SetObjectParameter(object_index, "jointPositionOffsetVector", full.copy())
        full[self.joints] = velocity_offset
        self.mbs.SetObjectParameter(object_index, "jointVelocityOffsetVector", full.copy())
        full[self.joints] = force
        self.mbs.SetObjectParameter(object_index, "jointForceVector", full)
        return Actuation(commanded=commanded, applied=applied, saturated=saturated)


    def realised_torques(self, state: MeasuredState) -> np.ndarray | None:
        """What a continuous servo applied over the period now ended (N m, 32): its PD at ``state``, the period's
        end as the encoders read it, with the period's gains, offsets and held torque; None for held torques."""
        if self.servo_period is None:
            return None
        stiffness, damping, positions, velocities, held = self.servo_period
        return (stiffness * (positions - state.q[self.robot.actuated_q])
                + damping * (velocities - state.v[self.robot.actuated_v]) + held)


def _vector(values, size: int, name: str, time: float, default: float | None = None) -> np.ndarray:
    if values is None:
        if default is None:
            raise PlantError(f"t = {time:.3f} s: command lacks {name}")
        return np.full(size, default)
    array = np.asarray(values, dtype=float)
    if array.shape != (size,):
        raise PlantError(f"t = {time:.3f} s: command {name} has shape {array.shape}, expected ({size},)")
    return array
