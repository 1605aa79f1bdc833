"""PlaCo's whole-body dynamics solver on logged TALOS states: the C++ peer of ``bench/bench_peer.py``.

Runs in its own environment (PlaCo 0.10.2 requires pinocchio 3.8, the project runs 4.1), so it imports only
numpy and placo. Reads ``states.npz`` written by the parent, writes ``peer.npz`` beside it.

The problem, as PlaCo states it, mirrors TSID torque's (``control/tsid_problem.py``):
- each sole a frame task, hard (an equality, as TSID's feet are), and a planar contact (PlaCo's ``Contact6D``,
  the sole's length and width, friction coefficient ``mu``, unilateral) active while the plan has it in contact;
- the CoM task (soft, weight 1e3), the waist orientation (weight 1), the posture toward half-sitting (weight
  0.1; one joints task per distinct posture gain, so each joint keeps its own Table I gain), all
  ``a* = a_ref + K_p e + K_d de`` with the parent's gains;
- torque, joint position and velocity limits (PlaCo's, from the URDF, over dt = 1 ms).
Left out, because PlaCo's dynamics solver has no such task or bound: the centroidal angular momentum task
(weight 2e-2), the minimum normal force (10 N) and the contact force ramp. PlaCo's own regularisation
(torque cost 1e-3) stays at its default.

Timed per state, as the project's controller step is: the kinematics update, the targets and the solve
(``time.perf_counter`` wall and ``time.thread_time`` CPU, ms).
"""

from __future__ import annotations

import os
import sys
import time
from importlib import metadata
from pathlib import Path

import numpy as np
import placo

FEET = ("left", "right")


def build(inputs):
    """The robot and the solver with its tasks and contacts, gains and weights from ``inputs``."""
    robot = placo.RobotWrapper(str(inputs["urdf"]), placo.Flags.ignore_collisions)
    names = [str(name) for name in inputs["joint_names"]]
    if list(robot.joint_names()) != names:
        raise SystemExit(f"placo_dynamics: PlaCo's joint order differs from the project's: {list(robot.joint_names())}")
    solver = placo.DynamicsSolver(robot)
    solver.dt = float(inputs["period"])
    solver.mask_fbase(False)
    solver.enable_torque_limits(True)
    solver.enable_joint_limits(True)
    solver.enable_velocity_limits(True)
    feet = {}
    for foot in FEET:
        frame = f"{foot}_sole_link"
        task = solver.add_frame_task(frame, np.eye(4))
        task.configure(frame, "hard", 1.0, 1.0)
        for part in (task.position(), task.orientation()):
            part.kp, part.kd = float(inputs["feet_kp"]), float(inputs["feet_kd"])
        contact = solver.add_planar_contact(task)
        contact.length, contact.width = float(inputs["sole_length"]), float(inputs["sole_width"])
        contact.mu, contact.unilateral = float(inputs["friction"]), True
        feet[foot] = (task, contact)
    com = solver.add_com_task(np.zeros(3))
    com.configure("com", "soft", float(inputs["com_weight"]))
    com.kp, com.kd = float(inputs["com_kp"]), float(inputs["com_kd"])
    waist = solver.add_orientation_task("base_link", np.eye(3))
    waist.configure("waist", "soft", float(inputs["waist_weight"]))
    waist.kp, waist.kd = float(inputs["waist_kp"]), float(inputs["waist_kd"])
    gains, posture = np.asarray(inputs["posture_kp"]), np.asarray(inputs["posture"])
    for gain in np.unique(gains):
        joints = solver.add_joints_task()
        joints.configure(f"posture {gain:g}", "soft", float(inputs["posture_weight"]))
        joints.kp, joints.kd = float(gain), float(2.0 * np.sqrt(gain))
        joints.set_joints({names[j]: float(posture[j]) for j in np.flatnonzero(gains == gain)})
    return robot, solver, feet, com, waist


def transform(rotation, position):
    matrix = np.eye(4)
    matrix[:3, :3], matrix[:3, 3] = rotation, position
    return matrix


def run(inputs):
    robot, solver, feet, com, waist = build(inputs)
    count = len(inputs["q"])
    torques = np.zeros((count, len(inputs["joint_names"])))
    wall, cpu = np.zeros(count), np.zeros(count)
    success = np.zeros(count, dtype=bool)
    for i in range(count):
        start, cpu_start = time.perf_counter(), time.thread_time()
        robot.state.q, robot.state.qd = inputs["q"][i], inputs["v"][i]
        robot.update_kinematics()
        for k, foot in enumerate(FEET):
            task, contact = feet[foot]
            task.T_world_frame = transform(inputs[f"{foot}_rotation"][i], inputs[f"{foot}_position"][i])
            twist, acceleration = inputs[f"{foot}_twist"][i], inputs[f"{foot}_acceleration"][i]
            position, orientation = task.position(), task.orientation()
            position.dtarget_world, position.ddtarget_world = twist[:3], acceleration[:3]
            orientation.omega_world, orientation.domega_world = twist[3:], acceleration[3:]
            contact.active = bool(inputs["contacts"][i, k])
        com.target_world = inputs["com_position"][i]
        com.dtarget_world, com.ddtarget_world = inputs["com_velocity"][i], inputs["com_acceleration"][i]
        waist.R_world_frame = inputs["waist_rotation"][i]
        waist.omega_world = inputs["waist_angular_velocity"][i]
        result = solver.solve(False)
        wall[i], cpu[i] = time.perf_counter() - start, time.thread_time() - cpu_start
        success[i] = result.success
        torques[i] = np.asarray(result.tau)[6:]
    return {"wall_ms": wall * 1e3, "cpu_ms": cpu * 1e3, "torques": torques, "success": success,
            "version": np.array(metadata.version("placo"))}


def main(directory: str) -> int:
    folder = Path(directory)
    with np.load(folder / "states.npz") as stored:
        inputs = {name: stored[name] for name in stored.files}
    os.environ.setdefault("ROS_PACKAGE_PATH", str(inputs["package_path"]))
    np.savez(folder / "peer.npz", **run(inputs))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1]))
