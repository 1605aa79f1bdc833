"""TSID torque beside a C++ whole-body QP: PlaCo's dynamics solver on the same walk20 states, side by side.

The states are those of ``bench/bench_controllers.py``'s TSID torque replay (every 1 ms sample of the
walk20 reference: its configuration, the finite-difference velocity, the planned contacts), with the same
reference sample each step. The project's TSID torque steps through them in this process; PlaCo
(``bench/peers/placo_dynamics.py``, the problem it states and what it leaves out) in a child process of its own
environment, ``.venv-peer`` beside the repository's ``.venv``: PlaCo 0.10.2 requires pinocchio 3.8 and the
project runs 4.1, so the two cannot share one. The environment is made on first use (``pip install
placo==0.10.2``, about 600 MB); ``BENCH_PEER_PYTHON`` names another interpreter that has PlaCo.

Both run ``REPEATS`` times, interleaved (``BENCH_PEER_REPEATS``), and each step's time is its median over
the repeats. Reported, ms per step, in double and in single support: median and 99th percentile of the wall
time and the mean thread CPU time of each, the ratio project / PlaCo of the medians and its range over the
single repeats; the torque difference
(median over steps of max_j |tau_j - tau_j,PlaCo|, N m), which measures how alike the two problems are,
not a tolerance; and PlaCo's failed solves.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bench.bench_controllers import SCENARIO, replay_states
from control.gains import tsid_torque_gains
from control.reference_sample import ReferenceReader
from control.registry import make_controller
from control.tsid_problem import FRICTION_COEFFICIENT
from planning.reference import load_reference, reference_path
from robot.talos import FOOT_NAMES, load_talos

REPOSITORY = Path(__file__).resolve().parents[1]
PEER_ENVIRONMENT = REPOSITORY / ".venv-peer"
PLACO_REQUIREMENT = "placo==0.10.2"
PEER_SCRIPT = Path(__file__).resolve().parent / "peers" / "placo_dynamics.py"
REPEATS = 3  # interleaved runs of both solvers; each step's time is its median over them


def _imports_placo(python: Path) -> bool:
    try:
        return subprocess.run([str(python), "-c", "import placo"], capture_output=True).returncode == 0
    except OSError:  # missing or not executable
        return False


def peer_python() -> Path | None:
    """An interpreter with PlaCo: ``BENCH_PEER_PYTHON``, or ``.venv-peer``, made here when missing."""
    named = os.environ.get("BENCH_PEER_PYTHON")
    if named:
        if not _imports_placo(Path(named)):
            print(f"peer: BENCH_PEER_PYTHON={named} is not an interpreter that imports placo")
            return None
        return Path(named)
    python = PEER_ENVIRONMENT / "bin" / "python"
    if _imports_placo(python):
        return python
    print(f"peer: making {PEER_ENVIRONMENT.name} with {PLACO_REQUIREMENT} (first use, a few minutes)", flush=True)
    base = getattr(sys, "_base_executable", sys.executable)
    steps = ([base, "-m", "venv", str(PEER_ENVIRONMENT)],
             [str(python), "-m", "pip", "install", "--quiet", PLACO_REQUIREMENT, "numpy"])
    for step in steps:
        result = subprocess.run(step, capture_output=True, text=True)
        if result.returncode != 0:
            last = (result.stderr.strip().splitlines() or ["no message"])[-1]
            print(f"peer: `{' '.join(step)}` failed: {last}")
            return None
    return python


def peer_inputs(reference) -> tuple[dict, list]:
    """The replay states and reference samples as arrays for the child, and the states for the project."""
    robot = load_talos()
    gains = tsid_torque_gains(SCENARIO)
    reader = ReferenceReader(reference)
    states = [state for _, state in replay_states(reference)]
    samples = [reader.sample(i) for i in range(len(states))]
    urdf = Path(robot.urdf_path)
    inputs = {
        "urdf": str(urdf), "joint_names": np.array(robot.actuated_joint_names),
        "package_path": str(urdf.parents[4]),  # holds example-robot-data/, the root of the URDF's package:// paths
        "period": reference.period, "q": np.array([s.q for s in states]), "v": np.array([s.v for s in states]),
        "contacts": np.column_stack([reference.contact(foot) for foot in FOOT_NAMES]).astype(bool)[: len(states)],
        "sole_length": robot.sole.x_max - robot.sole.x_min, "sole_width": robot.sole.y_max - robot.sole.y_min,
        "friction": FRICTION_COEFFICIENT, "feet_kp": gains.feet, "feet_kd": gains.feet_damping,
        "com_kp": gains.com, "com_kd": gains.com_damping, "com_weight": gains.com_weight,
        "waist_kp": gains.waist, "waist_kd": gains.waist_damping, "waist_weight": gains.waist_weight,
        "posture_kp": gains.posture, "posture_weight": gains.posture_weight,
        "posture": robot.half_sitting[robot.limits.configuration_columns],
        "com_position": np.array([s.com_position for s in samples]),
        "com_velocity": np.array([s.com_velocity for s in samples]),
        "com_acceleration": np.array([s.com_acceleration for s in samples]),
        "waist_rotation": np.array([s.waist_rotation for s in samples]),
        "waist_angular_velocity": np.array([s.waist_angular_velocity for s in samples]),
    }
    for foot in FOOT_NAMES:
        inputs[f"{foot}_rotation"] = np.array([s.feet[foot].placement.rotation for s in samples])
        inputs[f"{foot}_position"] = np.array([s.feet[foot].placement.translation for s in samples])
        inputs[f"{foot}_twist"] = np.array([s.feet[foot].twist for s in samples])
        inputs[f"{foot}_acceleration"] = np.array([s.feet[foot].acceleration for s in samples])
    return inputs, states


def project_replay(reference, states) -> dict:
    """The project's TSID torque on the states: wall and thread CPU ms per step and its torques."""
    robot = load_talos()
    controller = make_controller("tsid-torque", robot, scenario=SCENARIO)
    controller.reset(states[0], reference)
    wall, cpu, torques = np.zeros(len(states)), np.zeros(len(states)), np.zeros((len(states), robot.n_actuated))
    for index, state in enumerate(states):
        start, cpu_start = time.perf_counter(), time.thread_time()
        command = controller.step(state.time, state, index)
        wall[index], cpu[index] = time.perf_counter() - start, time.thread_time() - cpu_start
        torques[index] = command.joint_torques
    return {"wall_ms": wall * 1e3, "cpu_ms": cpu * 1e3, "torques": torques}


def _cells(result: dict, mask: np.ndarray) -> tuple[float, float, float]:
    wall = result["wall_ms"][mask]
    return float(np.median(wall)), float(np.percentile(wall, 99)), float(np.mean(result["cpu_ms"][mask]))


def _peer_replay(python: Path, directory: str) -> dict | None:
    child = subprocess.run([str(python), str(PEER_SCRIPT), directory], capture_output=True, text=True)
    if child.returncode != 0:
        print(f"peer: PlaCo's run failed: {(child.stderr.strip().splitlines() or ['no message'])[-1]}")
        return None
    with np.load(Path(directory) / "peer.npz") as stored:
        return {name: stored[name] for name in stored.files}


def _per_step_median(results: list[dict]) -> dict:
    """Each step's median time over the repeats (one disturbed repeat does not move it); the first's torques."""
    merged = dict(results[0])
    for name in ("wall_ms", "cpu_ms"):
        merged[name] = np.median(np.array([result[name] for result in results]), axis=0)
    return merged


def main() -> None:
    python = peer_python()
    if python is None:
        print("peer: no interpreter with PlaCo; the peer part is skipped")
        return
    reference = load_reference(reference_path(SCENARIO), period=0.001)
    inputs, states = peer_inputs(reference)
    repeats = int(os.environ.get("BENCH_PEER_REPEATS", REPEATS))
    double = inputs["contacts"].all(axis=1)
    phases = {"double support": double, "single support": ~double}
    print(f"peer on {SCENARIO} replay ({len(states)} states, TSID torque's problem), {repeats} interleaved repeats; "
          f"load {os.getloadavg()[0]:.1f}", flush=True)
    ours_runs, peer_runs = [], []
    with tempfile.TemporaryDirectory(prefix="talos-wbc-peer-") as directory:
        np.savez(Path(directory) / "states.npz", **inputs)
        for _ in range(repeats):
            ours_runs.append(project_replay(reference, states))
            peer = _peer_replay(python, directory)
            if peer is None:
                return
            peer_runs.append(peer)
    spread = [[_cells(o, mask)[0] / _cells(p, mask)[0] for o, p in zip(ours_runs, peer_runs)] for mask in phases.values()]
    ours, peer = _per_step_median(ours_runs), _per_step_median(peer_runs)
    label = f"PlaCo {peer['version']}"
    print(f"{'ms per step':<24} {'double support: median p99 CPU':>33} {'single support: median p99 CPU':>33}")
    for name, result in (("talos-wbc tsid-torque", ours), (label, peer)):
        cells = "".join(f"{' '.join(f'{value:7.3f}' for value in _cells(result, mask)):>33}" for mask in phases.values())
        print(f"{name:<24} {cells}")
    ratios = [_cells(ours, mask)[0] / _cells(peer, mask)[0] for mask in phases.values()]
    print(f"{'project / PlaCo, median':<24} {ratios[0]:>33.2f} {ratios[1]:>33.2f}")
    ranges = [f"{min(values):.2f}-{max(values):.2f}" for values in spread]
    print(f"{'  each repeat':<24} {ranges[0]:>33} {ranges[1]:>33}")
    difference = np.max(np.abs(ours["torques"] - peer["torques"]), axis=1)
    failed = sum(int((~run["success"]).sum()) for run in peer_runs)
    print(f"torques: median over steps of the largest joint difference {np.median(difference):.1f} N m "
          f"(99th percentile {np.percentile(difference, 99):.1f}); PlaCo failed {failed} solves")


if __name__ == "__main__":
    main()
