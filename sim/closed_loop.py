"""The closed-loop runner: plant + controller at the control period, logged as a ``RunLog``.

At each control instant ``t_k = k T`` (T = control period, 1 ms by default)
the runner senses the plant, evaluates the measured CoM ``c``, its velocity,
the DCM ``xi = c + c_dot / omega`` and the centroidal angular momentum with
pinocchio on the measured (q, v), checks for a fall, asks the controller for
a command at reference sample ``min(k, N - 1)`` and hands it to the plant for
the period ``[t_k, t_k+1)``. Row k of every channel is that instant; ``applied_torques`` row k is what
the drives applied over the period (``sim.plant.joint_drives.APPLIED_TORQUES``), written at t_k+1.

The run ends early, keeping the log so far, on: a fall (``fell``); a ``ControlError``, a non-finite
command or anything the controller's code raises or returns against the protocol (``controller_error``,
one line naming its spec or name, the method and the time: ``sim.guarded_controller``); the median wall
time of the last ``STEP_BUDGET_WINDOW`` steps over ``ClosedLoopSettings.step_budget`` (``too_slow``); a
KeyboardInterrupt (``interrupted``, at the last instant whose state is logged); a non-finite state or an
integrator failure (``integrator_failed``). ``event_time`` is the instant of the event, whose row holds
the state and no command; a failing ``reset`` leaves a one-row log (the initial state).

``ClosedLoopSettings.sensing`` (``sim.sensing.settings``) chooses what the controller reads: the plant's
truth (default, ``ideal``) or the estimate of the sensing chain (sensors, filters, base estimator;
``sim.sensing.chain``, in numpy or with ``sensing.compiled`` as numba kernels, the same to round-off),
``latency`` periods between a measurement and its command. The log's q, v, wrenches, CoPs and ZMP stay the
truth (the metrics judge what the robot really did); the estimate is logged beside them as
``estimated_q``, ``estimated_v`` and ``estimated_zmp``. With hip flexibility
(``sim.actuation.hip_flexibility``) the joint encoders, in both paths, read the drive side (the joints' own
angles, without the springs' deflection, ``TalosPlant.encoder_view``), and the deflections are logged as
``hip_deflection`` (rad; PAL's flexible hips: left pitch, left roll, right pitch, right roll; the coaxial
springs: left and right roll; only then, so other logs keep their arrays); the controllers' hip
compensations (``flexibility_compensation``, ``sim.flexibility_compensation``) estimate and offset them.
The loop logs what the sensors give (q, v, wrenches, CoPs, ZMP, contacts); the CoM, its velocity, the
angular momentum and the sole placements follow from (q, v) after the loop (``sim.run_channels``), within
the run's wall time. Wall time is split between the controller, the rest of the Python side (sensing, fall
checks, logging, derived channels) and Exudyn. The runner times each ``step`` itself (``step_wall_time``,
``time.perf_counter``, Table VIII's figure; ``step_cpu_time``, ``time.thread_time``; s), beside the
controller's own account (``setup_time``, ``solve_time``: ``last_timing``, logged, not trusted).
"""

from __future__ import annotations

import sys
import time as clock
from collections import deque
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from control.command import Command, ControlError
from control.controller import Controller, ControllerFailure, check_controller
from planning.reference import Reference
from planning.scenarios.scenario import Scenario
from planning.settings_digest import plain
from robot.constants import GRAVITY
from robot.talos import FOOT_NAMES, RobotDescription, load_talos
from sim.plant.exudyn_module import MODULE_NAME as EXUDYN_MODULE_NAME
from sim.fall_detection import FallDetector, FallThresholds
from sim.flexibility_compensation import FlexibilityCompensation, FlexibilityCompensator
from sim.guarded_controller import STEP_BUDGET_WINDOW, GuardedController, StepBudget
from sim.plant.talos_plant import APPLIED_TORQUES, PlantError, PlantSettings, TalosPlant
from sim.run_channels import ChannelRecorder, derived_channels
from sim.run_log import RunLog
from sim.sensing.settings import SensingSettings, profile_name
from sim.setting_checks import require_number
from sim.plant.terrain_contact import static_penetration

if TYPE_CHECKING:
    from control.measurement import MeasuredState
    from sim.sensing.chain import SensingChain  # imported by the runs that estimate only


@dataclass(frozen=True)
class Push:
    """A constant external force (N, world frame) on the waist over [start, start + duration) s."""

    start: float
    duration: float
    force: tuple[float, float, float]

    def active(self, time: float) -> bool:
        return self.start - 1e-9 <= time < self.start + self.duration - 1e-9


@dataclass(frozen=True)
class ClosedLoopSettings:
    """Everything that defines a simulated run besides scenario, reference and controller."""

    plant: PlantSettings = field(default_factory=PlantSettings)
    fall: FallThresholds = field(default_factory=FallThresholds)
    duration: float | None = None  # s; None: the reference's duration
    pushes: tuple[Push, ...] = ()
    profile: str = "ideal"  # the plant profile these settings came from (sim.profiles), for the run log
    sensing: SensingSettings = field(default_factory=SensingSettings)  # default: the plant's truth
    flexibility_compensation: FlexibilityCompensation = field(default_factory=FlexibilityCompensation)  # default: none
    # CPU seconds of this process allowed per simulated second (counted from t = -1 s); past it the
    # run ends as a controller error (a controller whose QPs sit at their iteration caps every period
    # would take hours). None: no limit. CPU time, not wall time: a loaded machine does not trip it.
    cpu_budget: float | None = None
    # Wall seconds one controller step may take, as the median of the last STEP_BUDGET_WINDOW steps (so one
    # step delayed by the machine's load does not trip it); past it the run ends as too_slow. None: no limit.
    step_budget: float | None = None

    def __post_init__(self) -> None:
        require_number(self, "duration", 0.0, strict_minimum=True, optional=True)
        require_number(self, "cpu_budget", 0.0, strict_minimum=True, optional=True)  # CPU s per simulated s
        require_number(self, "step_budget", 0.0, 60.0, strict_minimum=True, optional=True)  # wall s per step

    @property
    def control_period(self) -> float:
        return self.plant.control_period


class _ClosedLoop:
    def __init__(self, robot: RobotDescription, scenario: Scenario, reference: Reference, controller: Controller,
                 settings: ClosedLoopSettings, progress: bool, label: str | None) -> None:
        self.robot = robot
        self.scenario = scenario
        self.reference = reference
        self.controller = controller
        self.guard = GuardedController(controller, label)  # every call guarded, every step timed
        self.step_budget = None if settings.step_budget is None else StepBudget(settings.step_budget)
        self.settings = settings
        self.progress = progress
        self.period = settings.control_period
        if abs(reference.period - self.period) > 1e-9:
            raise ValueError(
                f"reference period {reference.period} s differs from the control period {self.period} s; resample it"
            )
        self.duration = reference.duration if settings.duration is None else float(settings.duration)
        self.count = int(round(self.duration / self.period)) + 1
        self.omega = float(reference.metadata.get("omega", np.sqrt(GRAVITY / reference.metadata["com_height"])))
        self.zmp_plane_height = float(reference.metadata.get("zmp_plane_height", 0.0))
        self.recorder = ChannelRecorder(self.count)
        self.fall = FallDetector(robot, tuple(scenario.surfaces), settings.fall)
        self.event_time: float | None  # s, the instant the run ended early (set with the status)
        self.status, self.event_time, self.message = "completed", None, ""
        self.controller_time = 0.0  # wall s of the steps, the runner's measure
        self.controller_cpu_time = 0.0  # thread CPU s of the steps
        self.python_time = 0.0
        self.contact_reference = {foot: reference.contact(foot) for foot in FOOT_NAMES}
        self.compensation = FlexibilityCompensator.of_run(robot, settings, self.contact_reference)  # no-op when off
        sensing = settings.sensing
        self.sensing: SensingChain | None = None  # None: the controller reads the plant's truth
        self.latency = sensing.latency
        self.pending: deque[Command] = deque()  # commands not yet acting (latency)
        self.sensing_time = 0.0
        self.sensing_cpu_time = 0.0  # thread CPU: what a dedicated core would take

    def end(self, status: str, time: float, message: str) -> bool:
        self.status, self.event_time, self.message = status, round(float(time), 9), message
        return False

    def sample(self, plant: TalosPlant, time: float) -> bool:
        """One control instant: sense, log, check, control. Returns False to stop."""
        try:
            return self._sample(plant, time)
        except KeyboardInterrupt:
            return self.interrupt(plant)

    def _sample(self, plant: TalosPlant, time: float) -> bool:
        start = clock.perf_counter()
        row = int(round(time / self.period))
        state = plant.measure(time)
        if not (np.isfinite(state.q).all() and np.isfinite(state.v).all()):
            return self.end("integrator_failed", time, f"t = {time:.3f} s: non-finite state")
        self.recorder.put_sensors(row, state)  # what follows from (q, v) is derived in ``finish``
        realised = plant.realised_torques(state) if row > 0 else None  # a continuous servo's over the period ended
        if realised is not None:
            self.recorder.put(row - 1, "applied_torques", realised)
        if plant.deflection.size:  # hip flexibility: the springs' deflection (rad), only then (default logs unchanged)
            self.recorder.put(row, "hip_deflection", plant.deflection)
        self.recorder.rows = row + 1
        fall = self.fall.check(plant.data)  # the joint placements the sensing just computed at q
        if fall is not None:
            self.log_missing_actuation(row)
            return self.end("fell", time, f"t = {time:.3f} s: {fall}")
        if row >= self.count - 1:
            self.log_missing_actuation(row)
            self.python_time += clock.perf_counter() - start
            return False
        index = min(row, self.reference.sample_count - 1)
        encoders = plant.encoder_view(state)  # the state itself unless a joint is flexible (drive side)
        if self.sensing is not None:
            sensing_start, sensing_cpu_start = clock.perf_counter(), clock.thread_time()
            sensed = self.sensing.sense(state, plant.data, None if encoders is state else encoders.q[7:])
            self.sensing_time += clock.perf_counter() - sensing_start
            self.sensing_cpu_time += clock.thread_time() - sensing_cpu_start
            self.recorder.put_estimate(row, sensed)
        else:
            sensed = self.compensation.link_side(encoders)  # the hips link-side with the deflection estimator on
        try:
            outcome = self.guard.step(time, sensed, index)
        except (ControlError, ControllerFailure) as error:
            self.log_missing_actuation(row)
            return self.end(*_ending(error, time))
        command, times = self.compensation.command(outcome.command, sensed, index), outcome.times  # hip offset
        self.controller_time += times.wall
        self.controller_cpu_time += times.cpu
        slow = None if self.step_budget is None else self.step_budget.exceeded(times.wall)
        if slow is not None:
            self.log_missing_actuation(row)
            self.recorder.put_step_times(row, times)  # the step that tripped the budget stays in the log
            return self.end("too_slow", time, str(self.guard.failure("step", time, slow)))
        budget = self.settings.cpu_budget
        if budget is not None and clock.process_time() - self.cpu_start > budget * (time + 1.0):
            self.log_missing_actuation(row)
            used = clock.process_time() - self.cpu_start
            return self.end("controller_error", time, f"t = {time:.3f} s: over the CPU budget ({used:.0f} CPU s, "
                            f"{budget:g} per simulated s)")
        if self.latency:
            self.pending.append(command)  # the command of instant k acts from k + latency on
            command = self.pending.popleft() if len(self.pending) > self.latency else self.pending[0]
        if self.settings.pushes:
            force = sum((np.asarray(p.force, dtype=float) for p in self.settings.pushes if p.active(time)), np.zeros(3))
            plant.set_waist_force(force)
        try:
            actuation = plant.apply(command, state)
        except PlantError as error:
            self.log_missing_actuation(row)
            return self.end("controller_error", time, self.guard.refused_command(time, str(error)))
        put = self.recorder.put
        put(row, "commanded_torques", actuation.commanded)
        put(row, "applied_torques", actuation.applied)
        put(row, "saturated", actuation.saturated, dtype=bool)
        self.compensation.observe(actuation.commanded, sensed, put, row)  # the estimator's next torques; its channels
        self.recorder.put_step_times(row, times)
        put(row, "desired_zmp", outcome.desired_zmp)
        if self.progress and row % int(round(1.0 / self.period)) == 0 and row > 0:
            print(f"  t = {time:6.2f} s / {self.duration:.2f} s", file=sys.stderr, flush=True)
        self.python_time += clock.perf_counter() - start
        return True

    def log_missing_actuation(self, row: int) -> None:
        self.recorder.put_no_command(row, self.robot.n_actuated)

    def log_first_row(self, plant: TalosPlant, state: MeasuredState) -> None:
        """Row 0 (the initial state, no command), for a run that ends before its first sample."""
        self.recorder.put_sensors(0, state)
        if plant.deflection.size:
            self.recorder.put(0, "hip_deflection", plant.deflection)
        self.recorder.rows = 1
        self.log_missing_actuation(0)

    def interrupt(self, plant: TalosPlant) -> bool:
        """KeyboardInterrupt: end at the last instant whose state is logged, its command left out."""
        if self.recorder.rows == 0:
            self.log_first_row(plant, self.initial)
        row = self.recorder.rows - 1
        self.log_missing_actuation(row)
        return self.end(*_ending(KeyboardInterrupt(), row * self.period))

    def finish(self) -> dict[str, np.ndarray]:
        """All channels: the logged rows plus their kinematics, time, DCM and the reference (``sim.run_channels``)."""
        return derived_channels(
            self.recorder.result(), self.recorder.rows, self.robot, self.reference, self.contact_reference,
            self.period, self.omega,
        )

    def static_sinking(self) -> float:
        """Penetration (m) of the sole spheres carrying the robot's weight evenly at t = 0.

        The planner puts the soles exactly on the terrain; starting there, the robot would
        drop by this much and ring its sway modes for seconds, so it starts pre-loaded.
        """
        contact = self.settings.plant.contact
        if not contact.preload:
            return 0.0
        feet = sum(bool(self.contact_reference[foot][0]) for foot in FOOT_NAMES)
        return static_penetration(self.robot, contact, feet)

    def reset(self, plant: TalosPlant) -> bool:
        """The controller's reset on the state measured at t = 0 (the truth unless a joint is flexible)."""
        try:
            self.guard.reset(plant.encoder_view(self.initial), self.reference)
            return True
        except (ControlError, ControllerFailure, KeyboardInterrupt) as error:
            self.log_first_row(plant, self.initial)
            return self.end(*_ending(error, 0.0))

    def final_diagnostics(self) -> dict[str, Any] | None:
        """The controller's diagnostics for the metadata; a failure ends a completed run as controller_error."""
        last = max(self.recorder.rows - 1, 0) * self.period
        try:
            return plain(self.guard.diagnostics(last))
        except ControllerFailure as failure:
            if self.status == "completed":
                self.end("controller_error", last, str(failure))
            elif str(failure) != self.message:  # not the failure the run already ended on
                self.message = f"{self.message}; {failure}"
            return None

    def run(self) -> RunLog:
        robot, reference = self.robot, self.reference
        initial_q = reference.configuration(0)
        initial_q[2] -= self.static_sinking()
        plant = TalosPlant(robot, tuple(self.scenario.surfaces), initial_q, np.zeros(robot.nv), self.controller.mode,
                           self.settings.plant, zmp_plane_height=self.zmp_plane_height)
        wall_start = clock.perf_counter()
        cpu_start = self.cpu_start = clock.process_time()
        initial = self.initial = plant.measure(0.0)
        if self.settings.sensing.estimate:
            from sim.sensing.chain import SensingChain  # numpy; numba too with sensing.compiled (these runs only)

            self.sensing = SensingChain(
                robot, self.settings.sensing, self.period, np.asarray(self.settings.plant.gravity),
                self.settings.plant.contact.contact_force_threshold, self.zmp_plane_height,
                joint_correction=self.compensation.joint_correction,
            )
            self.sensing.reset(initial, plant.data)  # filters and estimator start at the true initial state
        keep_going = self.reset(plant) and self.sample(plant, 0.0)
        if keep_going:
            try:
                success, message = plant.run(self.duration, lambda t: self.sample(plant, t))
            except ControlError as error:
                success, message = True, ""
                self.end("controller_error", error.time, f"t = {error.time:.3f} s: {error.problem}")
            except KeyboardInterrupt:  # raised in the integrator's callback outside a sample
                success, message = True, ""
                self.interrupt(plant)
            if not success and self.status == "completed":
                last = (self.recorder.rows - 1) * self.period
                self.end("integrator_failed", last, f"t = {last:.3f} s: integrator failed: {message}")
        diagnostics = self.final_diagnostics()
        derive_start = clock.perf_counter()
        channels = self.finish()
        derive_time = clock.perf_counter() - derive_start
        self.python_time += derive_time
        wall_time = clock.perf_counter() - wall_start  # the derived channels count: a run ends with its log
        cpu_time = clock.process_time() - cpu_start
        simulated = max(self.recorder.rows - 1, 0) * self.period
        metadata = {
            "scenario": self.scenario.name,
            "controller": self.controller.name,
            "mode": self.controller.mode,
            "status": self.status,
            "event_time": self.event_time,
            "message": self.message,
            "control_period": self.period,
            "zmp_plane_height": self.zmp_plane_height,
            "omega": self.omega,
            "mass": robot.mass,
            "wall_time": wall_time,
            "simulated_time": simulated,
            "real_time_factor": simulated / wall_time if wall_time > 0 else None,
            "cpu_time": cpu_time,  # CPU s of this process: the factor a dedicated core would give on a shared machine
            "cpu_real_time_factor": simulated / cpu_time if cpu_time > 0 else None,
            "controller_wall_time": self.controller_time,  # the runner's timing of the steps
            "controller_cpu_time": self.controller_cpu_time,  # the same, thread CPU time (s)
            "python_wall_time": self.python_time,  # controller, sensing, fall checks, logging, derived channels
            "derived_channels_wall_time": derive_time,
            "exudyn_wall_time": max(wall_time - self.python_time, 0.0),
            "newton_iterations_per_step": plant.newton_iterations_per_step(),
            "exudyn_module": EXUDYN_MODULE_NAME,
            "largest_sample_delay": plant.largest_sample_delay,
            "jacobian_updates": plant.jacobian_updates(),
            "integrator_steps": plant.integrator_steps(),
            "profile": self.settings.profile,
            "applied_torques": APPLIED_TORQUES,
            "plant_settings": plain(self.settings.plant),
            "fall_thresholds": plain(self.settings.fall),
            "pushes": plain(self.settings.pushes),
            "sensing_profile": profile_name(self.settings.sensing),
            "sensing": plain(self.settings.sensing),
            **self.compensation.metadata(),  # only when on: default run logs keep their bytes
            "sensing_wall_time": self.sensing_time,  # sensors, filters and estimator (part of python_wall_time)
            "sensing_cpu_time": self.sensing_cpu_time,  # the same, thread CPU time (s)
            # what a controller reports of its own numerics (e.g. QPs solved with relaxed bounds)
            "controller_diagnostics": diagnostics,
        }
        if self.settings.cpu_budget is not None:  # only when set: default run logs keep their bytes
            metadata["cpu_budget"] = self.settings.cpu_budget
        if self.settings.step_budget is not None:
            metadata.update(step_budget=self.settings.step_budget, step_budget_window=STEP_BUDGET_WINDOW)
        log = RunLog(channels=channels, metadata=metadata)
        log.validate()
        return log


def _ending(error: BaseException, time: float) -> tuple[str, float, str]:
    """The status, time and message a run ends on when ``error`` stops it at ``time`` (s)."""
    if isinstance(error, KeyboardInterrupt):
        return "interrupted", time, f"t = {time:.3f} s: interrupted"
    problem = error.problem if isinstance(error, ControlError) else None  # a ControllerFailure names itself
    return "controller_error", time, str(error) if problem is None else f"t = {time:.3f} s: {problem}"


def run_closed_loop(
    scenario: Scenario,
    reference: Reference,
    controller: Controller,
    settings: ClosedLoopSettings = ClosedLoopSettings(),
    robot: RobotDescription | None = None,
    progress: bool = False,
    label: str | None = None,
) -> RunLog:
    """Simulate ``controller`` tracking ``reference`` on ``scenario``'s terrain; never raises on a fall, a
    controller's failure or a KeyboardInterrupt (the run's status says which). ``label`` names the controller
    in failure lines (an external controller's spec; default its ``name``)."""
    check_controller(controller, "run_closed_loop")
    runner = _ClosedLoop(robot or load_talos(), scenario, reference, controller, settings, progress, label)
    return runner.run()
