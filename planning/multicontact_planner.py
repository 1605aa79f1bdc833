"""Multi-contact planning of the ``platforms`` and ``stairs`` scenarios: centroidal optimisation,
swing feet, whole-body reconstruction with momentum feedback, and the reference output.

Pipeline (units SI; world frame):

1. the contact sequence with its reach and friction checks (``contact_sequence``);
2. the centroidal problem (``centroidal_problem``) from rest at the start stance
   (the half-sitting CoM above the start soles, lowered by ``com_height_offset``:
   bent knees keep the legs away from their reach limit) to rest at the goal (the
   same offset above the final soles), solved by the trust-region convex relaxation;
3. swing-foot trajectories (``multicontact_swing``), checked for clearance;
4. whole-body reconstruction by inverse kinematics sample by sample, warm started
   (``whole_body_ik``: both soles on their poses, the planned CoM, an upright
   waist, half-sitting posture); its centroidal angular momentum
   ``pin.computeCentroidalMomentum`` (velocities by central differences of q) is
   fed back as the angular-momentum target of the centroidal problem, which is
   solved again (``whole_body_iterations`` times), then the body is reconstructed
   for the final plan;
5. IPOPT (``ipopt_solver``) solves the final centroidal problem from the same
   initial guess; both solvers' objectives, exact residuals, iterations and wall
   times go into the summary;
6. checks (a ``MulticontactPlanningError`` if one fails): exact dynamics residual
   <= 1e-3 N and N m, friction and unilaterality to 1e-6 N, goal at rest, every
   standing sole on its surface to 1 mm, joints within their limits;
7. the reference: CoM, momentum and rate sampled exactly from the zero-order-hold
   plan, the planned wrench of each foot at its sole origin (force and moment of
   its corner forces), the ZMP from those wrenches with ``planning.zmp`` on the
   horizontal plane ``z = zmp_plane_height``.

ZMP plane: the mid-height between the lowest and the highest standing sole
origins of the walk (platforms: ~0.04 m; stairs: 0.30 m, since they climb 0.6 m).
With non-coplanar contacts the ZMP depends on the plane: a point on it moves by
``dz F_xy / F_z`` when the plane moves by ``dz``. The mid-range plane minimises
the largest height between the plane and a contact, hence the sensitivity of the
planned and measured ZMPs to horizontal forces; one plane for the whole walk keeps
the ZMP series continuous. ``com_height`` in the metadata is the mean CoM height
above the mean standing sole height and ``omega = sqrt(g / com_height)``; the DCM
channel is ``c + c_dot / omega``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import time

import numpy as np
import pinocchio as pin

from planning.centroidal_problem import GRAVITY, CentroidalProblem, CentroidalTrajectory
from planning.contact_sequence import ContactSequence, ankle_position, build_contact_sequence, reach_box
from planning.ipopt_solver import solve_with_ipopt
from planning.multicontact_swing import MulticontactSwing
from planning.reference import Reference
from planning.scenario import Footstep, Scenario
from planning.trust_region_solver import SolverReport, TrustRegionSolver
from planning.whole_body_ik import InverseKinematicsError, WholeBodyInverseKinematics
from planning.zmp import zmp_from_wrenches
from robot import FOOT_NAMES, RobotDescription, load_talos

PLANNER_VERSION = "1.0"
RESIDUAL_TOLERANCE = 1e-3  # N and N m
FRICTION_TOLERANCE = 1e-6  # N
SOLE_TOLERANCE = 1e-3  # m
REST_TOLERANCE = 1e-6  # m/s and kg m^2/s
REACH_MARGIN = 0.005  # m, rest CoMs kept this far inside the reach boxes


class MulticontactPlanningError(RuntimeError):
    """A plan failed one of its checks; the message says which and by how much."""


def settings_sha256(settings) -> str:
    """Hash of the settings dataclass as sorted JSON (the same as ``pipelines.plan_command`` expects)."""
    return hashlib.sha256(json.dumps(dataclasses.asdict(settings), sort_keys=True).encode()).hexdigest()


def _rotation_to_quaternion(rotation: np.ndarray) -> np.ndarray:
    return pin.Quaternion(rotation).normalized().coeffs().copy()  # x y z w


class FootTrajectories:
    """Both soles' poses and derivatives at the sample times (stance: fixed; swing: ``MulticontactSwing``)."""

    def __init__(self, robot: RobotDescription, scenario: Scenario, sequence: ContactSequence, times: np.ndarray):
        settings = scenario.planner_settings
        count = len(times)
        self.position = {foot: np.zeros((count, 3)) for foot in FOOT_NAMES}
        self.rotation = {foot: np.zeros((count, 3, 3)) for foot in FOOT_NAMES}
        self.channels = {
            f"{foot}_{name}": np.zeros((count, 3))
            for foot in FOOT_NAMES
            for name in ("linear_velocity", "angular_velocity", "linear_acceleration", "angular_acceleration")
        }
        self.swing_clearance = np.inf
        phase_index = np.array([sequence.phases.index(sequence.phase_at(t)) for t in times])
        for index, phase in enumerate(sequence.phases):
            mask = phase_index == index
            if not np.any(mask):
                continue
            for foot, step in phase.stance.items():
                self.position[foot][mask] = step.position
                self.rotation[foot][mask] = step.rotation
            if phase.swing_foot is not None:
                swing = MulticontactSwing(
                    phase.swing_from, phase.swing_to, phase.duration, robot.sole,
                    settings.swing_apex_height, settings.swing_clearance, scenario.surfaces,
                )
                self.swing_clearance = min(
                    self.swing_clearance, swing.check_clearance(scenario.surfaces, sequence.step_labels[phase.step])
                )
                motion = swing.sample(times[mask] - phase.start)
                foot = phase.swing_foot
                self.position[foot][mask] = motion.position
                self.rotation[foot][mask] = motion.rotation
                self.channels[f"{foot}_linear_velocity"][mask] = motion.linear_velocity
                self.channels[f"{foot}_angular_velocity"][mask] = motion.angular_velocity
                self.channels[f"{foot}_linear_acceleration"][mask] = motion.linear_acceleration
                self.channels[f"{foot}_angular_acceleration"][mask] = motion.angular_acceleration

    def pose(self, foot: str, index: int) -> np.ndarray:
        pose = np.eye(4)
        pose[:3, :3] = self.rotation[foot][index]
        pose[:3, 3] = self.position[foot][index]
        return pose


def reconstruct_whole_body(
    robot: RobotDescription, feet: FootTrajectories, com: np.ndarray, times: np.ndarray,
    initial_q: np.ndarray | None = None,
) -> np.ndarray:
    """Configurations (S, 39) by warm-started IK: soles on their poses, CoM on the plan, waist upright."""
    solver = WholeBodyInverseKinematics(robot)
    q = robot.half_sitting.copy() if initial_q is None else initial_q.copy()
    configurations = np.zeros((len(com), robot.nq))
    upright = np.eye(3)
    for index in range(len(com)):
        poses = {foot: feet.pose(foot, index) for foot in FOOT_NAMES}
        try:
            q = solver.solve(q, poses, com[index], upright)
        except InverseKinematicsError as error:
            distances = {foot: round(float(np.linalg.norm(com[index] - poses[foot][:3, 3])), 3) for foot in FOOT_NAMES}
            raise MulticontactPlanningError(
                f"whole-body reconstruction failed at t = {times[index]:.2f} s (CoM {np.round(com[index], 3).tolist()}, "
                f"CoM-to-sole distances {distances} m): {error}"
            ) from error
        configurations[index] = q
    return configurations


def whole_body_momentum(robot: RobotDescription, configurations: np.ndarray, period: float) -> np.ndarray:
    """Centroidal angular momentum (S, 3) of the reconstructed motion, velocities by central differences."""
    model, data = robot.model, robot.model.createData()
    momentum = np.zeros((len(configurations), 3))
    for index in range(1, len(configurations) - 1):
        velocity = pin.difference(model, configurations[index - 1], configurations[index + 1]) / (2.0 * period)
        pin.computeCentroidalMomentum(model, data, configurations[index], velocity)
        momentum[index] = data.hg.angular
    return momentum


def _com_offset(robot: RobotDescription, height_offset: float) -> np.ndarray:
    """Half-sitting CoM minus the mid-point of the two sole origins, lowered by ``-height_offset``."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, robot.half_sitting)
    soles = np.mean([data.oMf[robot.feet[f].sole_frame_id].translation for f in FOOT_NAMES], axis=0)
    return pin.centerOfMass(robot.model, data, robot.half_sitting) - soles + np.array([0.0, 0.0, height_offset])


def _stance_com(stance: dict[str, Footstep], offset: np.ndarray, settings) -> np.ndarray:
    """Rest CoM of a stance: ``offset`` above the soles' mid-point, moved into the stance's reach
    boxes (5 mm inside) when feet at different heights put it out of reach."""
    com = np.mean([step.position for step in stance.values()], axis=0) + offset
    lower, upper = reach_box(settings)
    ankles = np.array([ankle_position(step) for step in stance.values()])
    low = np.max(ankles + lower, axis=0) + REACH_MARGIN
    high = np.min(ankles + upper, axis=0) - REACH_MARGIN
    return np.clip(com, low, np.maximum(low, high))


def build_problem(
    robot: RobotDescription, scenario: Scenario, sequence: ContactSequence, momentum_target: np.ndarray | None = None
) -> CentroidalProblem:
    offset = _com_offset(robot, scenario.planner_settings.com_height_offset)
    return CentroidalProblem(
        robot,
        sequence,
        scenario.planner_settings,
        initial_com=_stance_com(sequence.initial_stance(), offset, scenario.planner_settings),
        final_com=_stance_com(sequence.final_stance(), offset, scenario.planner_settings),
        nominal_height=float(offset[2]),
        angular_momentum_target=momentum_target,
    )


def _sole_on_surface_error(robot: RobotDescription, scenario: Scenario, sequence: ContactSequence,
                           configurations: np.ndarray, times: np.ndarray) -> float:
    """Largest distance (m) of a standing sole corner from its surface plane, or outside its polygon."""
    model, data = robot.model, robot.model.createData()
    worst = 0.0
    for index, time_value in enumerate(times):
        phase = sequence.phase_at(time_value)
        pin.framesForwardKinematics(model, data, configurations[index])
        for foot, step in phase.stance.items():
            surface = scenario.surface(step.surface)
            placement = data.oMf[robot.feet[foot].sole_frame_id]
            corners = robot.sole.corners @ placement.rotation.T + placement.translation
            for corner in corners:
                distance = abs(float(surface.normal @ corner - surface.offset))
                outside = max(0.0, -surface.signed_distance_inside(corner))
                worst = max(worst, distance, outside)
    return worst


def _report_summary(prefix: str, report: SolverReport) -> dict[str, float]:
    return {
        f"{prefix}_objective": report.objective,
        f"{prefix}_residual_linear_N": report.residuals["linear"],
        f"{prefix}_residual_angular_Nm": report.residuals["angular"],
        f"{prefix}_friction_violation_N": report.friction_violation["friction"],
        f"{prefix}_unilaterality_violation_N": report.friction_violation["unilaterality"],
        f"{prefix}_iterations": float(report.iterations),
        f"{prefix}_inner_iterations": float(report.inner_iterations),
        f"{prefix}_wall_time_s": report.wall_time,
        f"{prefix}_solve_time_s": report.solve_time,
    }


def plan_multicontact(scenario: Scenario) -> tuple[Reference, dict[str, str | float]]:
    """Plan ``scenario`` (planner "centroidal"): the reference and the printed summary."""
    start = time.perf_counter()
    robot = load_talos()
    settings = scenario.planner_settings
    sequence = build_contact_sequence(scenario, settings)
    period = settings.stored_period
    count = int(round(sequence.duration / period)) + 1
    times = period * np.arange(count)
    feet = FootTrajectories(robot, scenario, sequence, times)

    problem = build_problem(robot, scenario, sequence)
    relaxation = TrustRegionSolver(problem).solve()
    feedback_changes = []
    configurations = None
    for _ in range(settings.whole_body_iterations):
        plan = problem.unpack(relaxation.x).sample(times)
        configurations = reconstruct_whole_body(robot, feet, plan["com_position"], times,
                                                None if configurations is None else configurations[0])
        momentum = whole_body_momentum(robot, configurations, period)
        stride = int(round(problem.dt / period))
        target = momentum[::stride][: problem.knot_count]
        problem = build_problem(robot, scenario, sequence, momentum_target=target)
        previous = plan["angular_momentum"]
        relaxation = TrustRegionSolver(problem).solve()
        feedback_changes.append(float(np.max(np.abs(problem.unpack(relaxation.x).sample(times)["angular_momentum"] - previous))))
    trajectory = problem.unpack(relaxation.x)
    plan = trajectory.sample(times)
    configurations = reconstruct_whole_body(robot, feet, plan["com_position"], times,
                                            None if configurations is None else configurations[0])
    final_momentum = whole_body_momentum(robot, configurations, period)
    ipopt = solve_with_ipopt(problem)

    summary = _checks(robot, scenario, sequence, problem, relaxation, ipopt, trajectory, configurations, times, feet)
    summary["whole_body_iterations"] = float(settings.whole_body_iterations)
    summary["momentum_feedback_change_kgm2s"] = max(feedback_changes, default=0.0)
    summary["plan_vs_whole_body_momentum_kgm2s"] = float(np.max(np.abs(final_momentum[1:-1] - plan["angular_momentum"][1:-1])))
    reference = _reference(robot, scenario, sequence, problem, trajectory, plan, configurations, times, feet)
    summary["zmp_plane_height_m"] = reference.metadata["zmp_plane_height"]
    summary["planning_wall_time_s"] = time.perf_counter() - start
    reference.metadata["summary"] = {k: v for k, v in summary.items()}
    return reference, summary


def _checks(robot, scenario, sequence, problem, relaxation, ipopt, trajectory, configurations, times, feet):
    summary: dict[str, str | float] = {"scenario": scenario.name, "planner": "centroidal"}
    summary.update(_report_summary("relaxation", relaxation))
    summary.update(_report_summary("ipopt", ipopt))
    summary["relaxation_gap_Nm"] = relaxation.relaxation_gap
    summary["objective_difference_percent"] = 100.0 * (relaxation.objective - ipopt.objective) / abs(ipopt.objective)
    summary["speedup_ipopt_over_relaxation"] = ipopt.wall_time / relaxation.wall_time
    x = relaxation.x
    last = problem.knot_count - 1
    goal_velocity = float(np.max(np.abs(x[problem.velocity_columns(last)])))
    goal_momentum = float(np.max(np.abs(x[problem.momentum_columns(last)]))) * problem.mass
    goal_error = float(np.max(np.abs(x[problem.com_columns(last)] - problem.final_com)))
    summary.update({"goal_velocity_mps": goal_velocity, "goal_angular_momentum_kgm2s": goal_momentum,
                    "goal_com_error_m": goal_error, "reach_box_violation_m": problem.reach_violation(x)})
    distances = []
    for k in range(problem.knot_count):
        for step in problem.standing_feet(k).values():
            distances.append(np.linalg.norm(trajectory.com[k] - ankle_position(step)))
    summary["com_to_ankle_min_m"] = float(min(distances))
    summary["com_to_ankle_max_m"] = float(max(distances))
    joints = configurations[:, 7:]
    margin = np.minimum(joints - robot.limits.position_lower, robot.limits.position_upper - joints)
    summary["joint_limit_margin_rad"] = float(np.min(margin))
    period = times[1] - times[0]
    rates = np.diff(joints, axis=0) / period
    summary["joint_velocity_ratio_max"] = float(np.max(np.abs(rates) / robot.limits.velocity))
    summary["sole_on_surface_error_m"] = _sole_on_surface_error(robot, scenario, sequence, configurations, times)
    summary["swing_clearance_min_m"] = float(feet.swing_clearance)
    # Friction use of each foot's resultant, max |F_t| / (mu F_n) (1 = on the pyramid), and of single corners.
    foot_use, corner_use = 0.0, 0.0
    mu = problem.settings.friction
    for blocks in problem.blocks:
        for block in blocks:
            local = x[block.columns] * problem.weight  # (4, 3) in the sole frame
            resultant = local.sum(axis=0)
            if resultant[2] > 1.0:
                foot_use = max(foot_use, float(np.max(np.abs(resultant[:2])) / (mu * resultant[2])))
            loaded = local[:, 2] > 1.0
            if np.any(loaded):
                corner_use = max(corner_use, float(np.max(np.abs(local[loaded, :2]) / (mu * local[loaded, 2:3]))))
    summary["friction_use_foot_max"] = foot_use
    summary["friction_use_corner_max"] = corner_use
    failures = []
    for name, report in (("relaxation", relaxation), ("ipopt", ipopt)):
        if max(report.residuals["linear"], report.residuals["angular"]) > RESIDUAL_TOLERANCE:
            failures.append(f"{name} dynamics residual {report.residuals}")
    if max(relaxation.friction_violation.values()) > FRICTION_TOLERANCE:
        failures.append(f"friction/unilaterality violated by {relaxation.friction_violation} N")
    if max(goal_velocity, goal_momentum) > REST_TOLERANCE:
        failures.append(f"goal not at rest (velocity {goal_velocity:.2e} m/s, momentum {goal_momentum:.2e})")
    if summary["sole_on_surface_error_m"] > SOLE_TOLERANCE:
        failures.append(f"a standing sole is {summary['sole_on_surface_error_m'] * 1000:.2f} mm off its surface")
    if summary["joint_limit_margin_rad"] < -1e-9:
        failures.append(f"joint limits exceeded by {-summary['joint_limit_margin_rad']:.2e} rad")
    if failures:
        raise MulticontactPlanningError(f"{scenario.name}: plan rejected: " + "; ".join(failures))
    return summary


def _reference(robot, scenario, sequence, problem, trajectory: CentroidalTrajectory, plan, configurations, times, feet):
    count = len(times)
    channels: dict[str, np.ndarray] = {}
    for name in ("com_position", "com_velocity", "com_acceleration", "angular_momentum", "angular_momentum_rate"):
        channels[name] = plan[name]
    sole_heights = [step.position[2] for phase in sequence.phases for step in phase.stance.values()]
    plane = 0.5 * (min(sole_heights) + max(sole_heights))
    points = np.zeros((count, len(FOOT_NAMES), 3))
    forces = np.zeros((count, len(FOOT_NAMES), 3))
    moments = np.zeros((count, len(FOOT_NAMES), 3))
    for i, foot in enumerate(FOOT_NAMES):
        origin = feet.position[foot]
        corner_forces = plan["corner_forces"][foot]  # (S, 4, 3)
        corner_positions = plan["corner_positions"][foot]
        force = corner_forces.sum(axis=1)
        standing = np.any(corner_forces != 0.0, axis=(1, 2))
        lever = np.where(standing[:, None, None], corner_positions - origin[:, None, :], 0.0)
        moment = np.cross(lever, corner_forces).sum(axis=1)
        channels[f"{foot}_wrench"] = np.hstack([force, moment])
        points[:, i], forces[:, i], moments[:, i] = origin, force, moment
        channels[f"{foot}_position"] = origin
        channels[f"{foot}_orientation"] = np.array([_rotation_to_quaternion(r) for r in feet.rotation[foot]])
        for name in ("linear_velocity", "angular_velocity", "linear_acceleration", "angular_acceleration"):
            channels[f"{foot}_{name}"] = feet.channels[f"{foot}_{name}"]
    channels["zmp"] = zmp_from_wrenches(points, forces, moments, plane)
    mean_sole_height = np.array([np.mean([s.position[2] for s in sequence.phase_at(t).stance.values()]) for t in times])
    com_height = float(np.mean(plan["com_position"][:, 2] - mean_sole_height))
    omega = math.sqrt(GRAVITY / com_height)
    channels["dcm"] = plan["com_position"] + plan["com_velocity"] / omega
    channels["base_position"] = configurations[:, :3]
    channels["waist_orientation"] = configurations[:, 3:7] / np.linalg.norm(configurations[:, 3:7], axis=1, keepdims=True)
    channels["posture"] = configurations[:, 7:]
    if np.any(np.isnan(channels["zmp"])):
        raise MulticontactPlanningError(f"{scenario.name}: the planned normal force vanishes somewhere (ZMP undefined)")
    settings = scenario.planner_settings
    metadata = {
        "scenario": scenario.name,
        "scenario_sha256": scenario.sha256,
        "planner": "centroidal",
        "planner_version": PLANNER_VERSION,
        "planner_parameters_sha256": settings_sha256(settings),
        "planner_parameters": dataclasses.asdict(settings),
        "stored_period": settings.stored_period,
        "com_height": com_height,
        "omega": omega,
        "zmp_plane_height": plane,
        "zmp_plane": "mid-height between the lowest and highest standing sole origins (see planning/multicontact_planner.py)",
        "time_step": problem.dt,
        "mass": problem.mass,
    }
    intervals = {foot: sequence.contact_intervals(foot) for foot in FOOT_NAMES}
    reference = Reference(time=times, channels=channels, contact_intervals=intervals, metadata=metadata)
    reference.validate()
    return reference


def format_summary(summary: dict[str, str | float]) -> str:
    """The two solvers side by side, then the checks."""
    lines = [f"{'':34s}{'relaxation (PIQP)':>20s}{'IPOPT':>16s}"]
    for key, label in (
        ("objective", "objective J"), ("residual_linear_N", "dynamics residual linear (N)"),
        ("residual_angular_Nm", "dynamics residual angular (N m)"), ("friction_violation_N", "friction violation (N)"),
        ("unilaterality_violation_N", "unilaterality violation (N)"), ("iterations", "iterations (outer)"),
        ("inner_iterations", "inner iterations (IPOPT; PIQP n/a)"), ("solve_time_s", "solver time (s)"),
        ("wall_time_s", "wall time incl. transcription (s)"),
    ):
        lines.append(f"{label:34s}{summary['relaxation_' + key]:>20.6g}{summary['ipopt_' + key]:>16.6g}")
    shown = {k for k in summary if k.startswith(("relaxation_", "ipopt_"))} - {"relaxation_gap_Nm"}
    for key, value in summary.items():
        if key not in shown:
            lines.append(f"{key:34s}{value:>20.6g}" if isinstance(value, float) else f"{key:34s}{value!s:>20s}")
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover - manual run until pipelines/plan_command exists
    import sys

    from planning.reference import reference_path
    from planning.scenario import load_scenario

    for name in sys.argv[1:] or ["platforms", "stairs"]:
        reference, summary = plan_multicontact(load_scenario(name))
        print(f"== {name}\n{format_summary(summary)}")
        reference.save(reference_path(name))
        print(f"wrote {reference_path(name)}")
