"""The simulated TALOS: Exudyn tree + foot contact + actuation, stepped per control period.

The plant integrates the tree's equations of motion (Exudyn coordinates x,
see ``sim.plant.coordinate_map``)

    M(x) x_ddot = f(x, x_dot) + tau_joints + J_c(x)^T lambda_contact

with implicit generalised-alpha (spectral radius ``spectral_radius``) at the
``integrator_step``; the Python side is called once per ``control_period``
(from Exudyn's post-step hook, at the end of the step that reaches the
control instant) to sense and to apply the next command. A step the
integrator had to halve grows back only where the doubled step still ends on
the control grid.

The constructor lists the parts (``sim.plant.plant_builders``: tree with its payload,
foot contact, rotors, drives, hip springs, solver settings); the drives act per period
(``sim.plant.joint_drives``: servo, torque loop, friction, saturation) and the sensed
state is read in the rigid model's coordinates (``sim.plant.ground_truth_readout``). With hip
flexibility (``sim.actuation.hip_flexibility``) the tree has more coordinates (PAL's flexible
hips: 42, the coaxial springs: 40); q, v are the truth in the rigid model's coordinates (PAL's:
``robot.flexible_hips.FlexibleHips.rigid_equivalent``: the thighs and below with their true
orientations;
coaxial: hip roll = drive side + deflection), ``deflection`` and ``deflection_rate`` the springs'
(rad, rad/s; PAL's: left pitch, left roll, right pitch, right roll), and the encoders
(``encoder_view``), the servo and the friction see the joints' own angles, the drive side.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from control.command import Command
from control.measurement import MeasuredState
from planning.scenarios.terrain import Surface
from robot.talos import RobotDescription
from sim.plant.exudyn_module import exu
from sim.plant.ground_truth_readout import GroundTruthReadout
from sim.plant.joint_drives import APPLIED_TORQUES, Actuation, JointDrives
from sim.plant.multibody_model import BASE_LINK
from sim.plant.plant_builders import (
    FlexibleTree,
    add_payload,
    add_reflected_rotor_inertia,
    build_flexible_tree,
    build_friction,
    build_hip_springs,
    build_servo,
    build_solver_settings,
    build_torque_loop,
    build_tree,
    build_tree_parameters,
    checked_initial_state,
    initial_coordinates,
    joint_coordinates,
)
from sim.plant.plant_settings import PlantError, PlantSettings
from sim.plant.terrain_contact import add_terrain_contact

# The plant's public names; settings and error are defined in sim.plant.plant_settings.
__all__ = ["APPLIED_TORQUES", "TIME_TOLERANCE", "Actuation", "PlantError", "PlantSettings", "TalosPlant"]

TIME_TOLERANCE = 1e-9  # s, matching integrator times to control instants


class TalosPlant:
    """TALOS in Exudyn on the given terrain, in one actuation mode; integrated once by ``run``."""

    def __init__(
        self,
        robot: RobotDescription,
        surfaces: tuple[Surface, ...],
        q: np.ndarray,
        v: np.ndarray,
        mode: str,
        settings: PlantSettings = PlantSettings(),
        zmp_plane_height: float = 0.0,
    ):
        q, v = checked_initial_state(robot, q, v, mode)
        self.robot = robot
        self.mode = mode
        self.settings = settings
        self.zmp_plane_height = float(zmp_plane_height)
        self.model = robot.model
        self.data = robot.model.createData()
        self.effort_limits = robot.limits.effort.copy()
        self.kp, self.kd = settings.servo.vectors(robot)
        # The Exudyn system, its items in this order (their numbering): tree, foot contact, rotors.
        self.system_container = exu.SystemContainer()
        self.mbs = self.system_container.AddSystem()
        self._flexible = build_flexible_tree(robot, settings.hip_flexibility)  # None: the rigid tree
        x, x_dot = initial_coordinates(q, v, self._flexible)
        layout = add_payload(build_tree_parameters(robot, self._flexible), robot, settings)
        self.tree = build_tree(self.mbs, layout, x, x_dot, settings)
        self.contact = add_terrain_contact(self.mbs, robot, self.tree, surfaces, settings.contact)
        self.armature = add_reflected_rotor_inertia(self.mbs, robot, self.tree, settings.rotor, self._flexible)
        self.mbs.Assemble()
        self._size = self.tree.parameters.size
        springs = 0 if self._flexible is None else self._flexible.deflections.size
        self.deflection = np.zeros(springs)  # rad, per spring at the last measurement
        self.deflection_rate = np.zeros(springs)  # rad/s
        self._drive_side = (q[robot.actuated_q].copy(), v[robot.actuated_v].copy())  # the joints' own (rad, rad/s)
        # The drives start at the servo's full gains (position mode) or none (torque mode).
        self._drives = JointDrives(
            robot, mode, self.mbs, self.tree.object_index,
            servo_gains=(self.kp, self.kd),
            effort_limits=self.effort_limits,
            joints=joint_coordinates(robot, self._flexible),  # the drive side of a flexible joint
            springs=build_hip_springs(self._size, self._flexible, settings.hip_flexibility),
            pid=build_servo(robot, mode, settings, self.effort_limits),
            torque_loop=build_torque_loop(mode, settings, self.effort_limits),
            friction=build_friction(robot, settings.friction),
            friction_smoothing=settings.friction.smoothing_velocity,
        )
        self._last_applied = np.zeros(robot.n_actuated)
        self._waist_force = np.zeros(3)
        self._initial = (x, x_dot)
        self._readout = GroundTruthReadout(
            robot, self.data, settings.contact.contact_force_threshold, self.zmp_plane_height,
            None if self._flexible is None else self._flexible.hips,
        )
        self.simulation_settings = build_solver_settings(settings)
        self.solver = exu.MainSolverImplicitSecondOrder()
        self.current_time = 0.0
        self.largest_sample_delay = 0.0  # s, integrator time past a control instant at its sample

    @property
    def flexible_tree(self) -> FlexibleTree | None:
        """The tree's hip flexibility (its flexible model, drive-side and deflection coordinates); None: rigid."""
        return self._flexible

    # ----------------------------------------------------------------- sensing
    def coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """Current Exudyn coordinates and rates (x, x_dot)."""
        if self.current_time == 0.0 and not self.solver.output.initializationSuccessful:
            return self._initial
        system = self.mbs.systemData
        return np.array(system.GetODE2Coordinates()), np.array(system.GetODE2Coordinates_t())

    def contact_generalized_force(self) -> np.ndarray:
        """Contact forces' contribution to the right-hand side (38,), Exudyn coordinates."""
        if self.current_time == 0.0 and not self.solver.output.initializationSuccessful:
            return np.zeros(self._size)
        return np.array(self.contact.general_contact.GetSystemODE2RhsContactForces(copy=True))

    def measure(self, time: float) -> MeasuredState:
        """Sensors at the current instant (pinocchio convention, ``sim.plant.ground_truth_readout``).

        Leaves ``self.data`` at the measured configuration: joint placements and Jacobians,
        and the two sole frames' placements (the other frames are not updated).
        """
        x, x_dot = self.coordinates()
        generalized = self.contact_generalized_force()
        flexible = self._flexible
        if flexible is not None:
            self._drive_side = (x[flexible.joints], x_dot[flexible.joints])
            self.deflection, self.deflection_rate = x[flexible.deflections], x_dot[flexible.deflections]
            if flexible.coaxial is not None:
                x, x_dot, _, _ = flexible.coaxial.to_rigid(x, x_dot)
                # coaxial: the contact's generalized force at delta equals the one at q_m, that of the true joint
                generalized = generalized[flexible.coaxial.rigid]
        return self._readout.read(time, x, x_dot, generalized, self._last_applied.copy())

    def encoder_view(self, state: MeasuredState) -> MeasuredState:
        """``state`` as the joint encoders see it: the joints' own angles and rates (the drive side).

        The state itself when the plant has no hip flexibility; call after ``measure`` of the same instant.
        """
        if self._flexible is None:
            return state
        q, v = state.q.copy(), state.v.copy()
        q[self.robot.actuated_q], v[self.robot.actuated_v] = self._drive_side
        return MeasuredState(
            time=state.time, q=q, v=v, wrenches=state.wrenches, centres_of_pressure=state.centres_of_pressure,
            zmp=state.zmp, contacts=state.contacts, applied_torques=state.applied_torques,
        )

    # ----------------------------------------------------------------- actuation
    def apply(self, command: Command, state: MeasuredState) -> Actuation:
        """Set the actuators for the coming control period (``sim.plant.joint_drives``)."""
        if command.mode != self.mode:
            raise PlantError(f"t = {state.time:.3f} s: {command.mode} command sent to a {self.mode}-mode plant")
        actuation = self._drives.apply(command, self.encoder_view(state))  # the drives act on the drive side
        self._last_applied = actuation.applied
        return actuation

    def realised_torques(self, state: MeasuredState) -> np.ndarray | None:
        """The torques the joints' drives applied over the control period that ends at ``state`` (N m, 32), where
        they differ from the ones ``apply`` returned (a continuous servo's, ``sim.plant.joint_drives``); else None."""
        if self._drives.servo_period is None:  # held torques: nothing to recompute, no drive-side view needed
            return None
        return self._drives.realised_torques(self.encoder_view(state))

    def set_waist_force(self, force: np.ndarray) -> None:
        """External force (N, world frame) on the waist link's origin, until changed."""
        force = np.asarray(force, dtype=float)
        if force.shape != (3,) or not np.all(np.isfinite(force)):
            raise PlantError(f"external force must be 3 finite numbers, got {force}")
        if np.array_equal(force, self._waist_force):
            return
        self._waist_force = force.copy()
        forces = [[0.0, 0.0, 0.0] for _ in range(self._size)]
        # Exudyn 1.13 adds linkForces to the tree with the opposite sign of the documented
        # "force acting on the link" (tests/sim/plant/test_sim_plant.py checks the CoM accelerates as F/m).
        forces[BASE_LINK] = list(-force)
        self.mbs.SetObjectParameter(self.tree.object_index, "linkForces", exu.Vector3DList(forces))

    def jacobian_updates(self) -> int:
        """Newton Jacobians computed so far (each costs 2 x 38 residual evaluations with contact)."""
        return int(self.solver.it.newtonJacobiCount)

    def integrator_steps(self) -> int:
        """Integrator steps taken so far (the control periods times the substeps, plus any reductions)."""
        return int(self.solver.it.currentStepIndex)

    def newton_iterations_per_step(self) -> float | None:
        """Average Newton iterations per integrator step so far (None before the first step)."""
        iterations = self.solver.it
        return iterations.newtonStepsCount / iterations.currentStepIndex if iterations.currentStepIndex else None

    # ----------------------------------------------------------------- stepping
    def run(self, duration: float, on_control_instant: Callable[[float], bool]) -> tuple[bool, str]:
        """Integrate to ``duration``, calling ``on_control_instant(t)`` at every control instant after 0.

        The callback returns False to stop. Returns (integrator succeeded, message).
        """
        period = self.settings.control_period
        integration = self.simulation_settings.timeIntegration
        integration.startTime = 0.0
        integration.endTime = duration
        integration.numberOfSteps = int(round(duration / self.settings.integrator_step))
        state = {"next": 1, "stopped": False, "error": None, "size": self.settings.integrator_step, "count": 0}
        largest_step = self.settings.integrator_step

        def recover_step_size(time: float) -> None:
            """Double a reduced step after ``step_recovery`` steps, when the doubled step ends on its own grid."""
            size = self.solver.it.currentStepSize
            if size >= largest_step * (1.0 - 1e-9):
                return
            if abs(size - state["size"]) > 1e-15:
                state["size"], state["count"] = size, 0
            state["count"] += 1
            doubled = 2.0 * size
            ratio = time / doubled
            if state["count"] >= self.settings.step_recovery and abs(ratio - round(ratio)) < 1e-6:
                self.solver.it.currentStepSize = min(doubled, largest_step)
                state["count"] = 0

        def post_step(mbs, time):
            recover_step_size(time)
            index = state["next"]
            if time < index * period - TIME_TOLERANCE:
                return True
            state["next"] = index + 1
            # After a step-size reduction the recovering steps may end past a control instant;
            # the sample then comes late by the overshoot, which is recorded.
            self.largest_sample_delay = max(self.largest_sample_delay, time - index * period)
            self.current_time = index * period
            try:
                keep_going = bool(on_control_instant(index * period))
            except BaseException as error:  # noqa: BLE001 - reported by the runner, never lost
                state["error"] = error
                keep_going = False
            if not keep_going:
                state["stopped"] = True
            return keep_going

        self.mbs.SetPostStepUserFunction(post_step)
        try:
            success = bool(self.solver.SolveSystem(self.mbs, self.simulation_settings))
            message = "" if success else self.solver.GetErrorString()
        except RuntimeError as error:  # exudyn.SolverError and the other Exudyn errors derive from it
            success, message = False, str(error)
        finally:
            self.mbs.SetPostStepUserFunction(0)
        if state["error"] is not None:
            raise state["error"]
        if state["stopped"]:
            return True, "stopped"
        return success, message or "completed"

