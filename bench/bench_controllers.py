"""Per-step compute time of the three whole-body controllers on walk20, beside the paper's Table VIII.

The controller steps through every sample of the walk20 reference
(10 491 steps) on an ideal plant: the "measured" state is the reference
itself for TSID torque (its configuration, finite-difference velocity) and the
controller's own integrated state for the position schemes, with the planned
ZMP. No simulator, so the figures are the controller alone: mean, median, p99 and max of set-up
(stabiliser, pinocchio, task and QP assembly) and solve (proxsuite, or the KKT solve of the
active-set shortcut or of a cascade level), in ms, and the mean thread CPU time of a step (what
a shared machine's load does not inflate); for the TSID controllers, how many of their QPs the
active-set shortcut solved and how many went to proxsuite. The same controllers in the
simulated closed loop: ``bench/bench_closed_loop.py``.

Peak resident memory of the process (MB) at the end. Table VIII (paper, 20 cm
walk): IK 0.5 ms average (2 ms peak); TSID position 1.2 ms (4.5 ms); TSID
torque 1.0 ms (2.8 ms).

``BENCH_CONTROLLERS_BEFORE=DIR`` (a source tree, e.g. ``git archive COMMIT | tar -x -C DIR``) times
each controller's replay with DIR's packages beside this tree's instead, each replay in a fresh
process, the two trees alternated ``BENCH_CONTROLLERS_REPEATS`` times (default 2): median and p99 of
the step over all its replays, the ratio before / after, and the largest difference between the two
trees' commands (every array of every step) beside the largest between two replays of each tree.
That floor is not zero for the TSID controllers: ProxQP's solves (the ~150 QPs a replay the active-set
shortcut does not take) round differently with the heap's layout, which differs from process to
process (Python's hash seed), by about 1e-13 N m on the same program and warm start.
"""

from __future__ import annotations

import os
import resource
import time

import numpy as np
import pinocchio as pin

from bench.measurement.child_process import in_fresh_process
from bench.measurement.source_tree import call_in_tree
from control.measurement import MeasuredState
from control.registry import make_controller
from planning.reference import load_reference, reference_path
from robot.talos import FOOT_NAMES, load_talos

PAPER_AVERAGE_MS = {"ik": 0.5, "tsid-position": 1.2, "tsid-torque": 1.0}
PAPER_PEAK_MS = {"ik": 2.0, "tsid-position": 4.5, "tsid-torque": 2.8}
CONTROLLERS = ("ik", "tsid-position", "tsid-torque")
SCENARIO = "walk20"


def replay_states(reference):
    robot = load_talos()
    count = reference.sample_count
    configurations = [reference.configuration(i) for i in range(count)]
    for i in range(count):
        following = configurations[min(i + 1, count - 1)]
        velocity = pin.difference(robot.model, configurations[i], following) / reference.period
        contacts = {foot: bool(reference.contact(foot)[i]) for foot in FOOT_NAMES} if i == 0 else None
        yield i, MeasuredState(
            time=float(reference.time[i]), q=configurations[i], v=velocity, wrenches={}, centres_of_pressure={},
            zmp=reference.zmp[i], contacts=contacts or {}, applied_torques=np.zeros(robot.n_actuated),
        )


def replay(name: str, reference, commands: list | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
    """Set-up, solve, total and thread CPU ms per step, and the diagnostics; each step's command arrays
    appended to ``commands`` when given."""
    robot = load_talos()
    controller = make_controller(name, robot, scenario=SCENARIO)
    states = list(replay_states(reference))
    controller.reset(states[0][1], reference)
    setup, solve, total, cpu = [], [], [], []
    for index, state in states:
        if controller.mode == "position" and index > 0:
            state.q, state.v = controller.q.copy(), controller.v.copy()  # ideal servo
        start, cpu_start = time.perf_counter(), time.thread_time()
        command = controller.step(state.time, state, index)
        total.append(time.perf_counter() - start)
        cpu.append(time.thread_time() - cpu_start)
        if commands is not None:
            commands.append(np.concatenate([np.ravel(array) for array in (command.joint_positions,
                            command.joint_velocities, command.joint_torques) if array is not None]))
        setup.append(controller.last_timing.setup)
        solve.append(controller.last_timing.solve)
    diagnostics = controller.diagnostics()
    return np.array(setup) * 1e3, np.array(solve) * 1e3, np.array(total) * 1e3, np.array(cpu) * 1e3, diagnostics


def statistics(values: np.ndarray) -> str:
    return f"{np.mean(values):6.3f} {np.median(values):6.3f} {np.percentile(values, 99):6.3f} {np.max(values):6.2f}"


def replay_summary(name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, str]:
    """One replay (run in a child, ``bench.measurement.source_tree``): total and CPU ms per step, the
    commands (one row a step), and the file the controllers came from."""
    import control

    reference = load_reference(reference_path(SCENARIO), period=0.001)
    commands: list = []
    _, _, total, cpu, _ = replay(name, reference, commands)
    return total, cpu, np.array(commands), str(control.__file__)


def largest_difference(first: list, second: list) -> float:
    """The largest absolute difference between any command of any replay in ``first`` and in ``second``."""
    return max(float(np.abs(a - b).max()) if a.shape == b.shape else np.inf for a in first for b in second)


def before_and_after(before: str, repeats: int) -> None:
    """Each controller's replay with ``before``'s packages and this tree's, alternated, in fresh processes."""
    print(f"controller step time on {SCENARIO} replay, ms, {repeats} replays per tree, alternated, each in a fresh process")
    print(f"before: {before}")
    print(f"{'controller':14s} {'before median / p99':>20s} {'after median / p99':>20s} {'before / after':>16s}"
          f"  {'CPU mean before / after':>24s}  command difference: trees (one tree's replays, before / after)")
    for name in CONTROLLERS:
        runs: dict[str | None, list] = {before: [], None: []}
        for _ in range(repeats):
            for tree in (before, None):
                runs[tree].append(in_fresh_process(call_in_tree, tree, "bench.bench_controllers", "replay_summary", name))
        commands = {tree: [run[2] for run in result] for tree, result in runs.items()}
        sources = {tree: {run[3] for run in result} for tree, result in runs.items()}
        if sources[before] == sources[None]:
            raise RuntimeError(f"both trees imported control from {sources[None]}")
        total = {tree: np.concatenate([run[0] for run in result]) for tree, result in runs.items()}
        cpu = {tree: np.concatenate([run[1] for run in result]) for tree, result in runs.items()}
        median = {tree: float(np.median(values)) for tree, values in total.items()}
        p99 = {tree: float(np.percentile(values, 99)) for tree, values in total.items()}
        per_replay = [float(np.median(b[0]) / np.median(a[0])) for b, a in zip(runs[before], runs[None])]
        between = largest_difference(commands[before], commands[None])
        within = {tree: largest_difference(commands[tree], commands[tree]) for tree in commands}
        print(
            f"{name:14s} {median[before]:9.3f} / {p99[before]:6.3f}   {median[None]:9.3f} / {p99[None]:6.3f}   "
            f"{median[before] / median[None]:5.2f} / {p99[before] / p99[None]:4.2f}  "
            f"{np.mean(cpu[before]):9.3f} / {np.mean(cpu[None]):6.3f}      {between:.1e} ({within[before]:.1e} / {within[None]:.1e})"
            f"  (median ratio per replay pair: {', '.join(f'{r:.2f}' for r in per_replay)})"
        )


def main() -> None:
    before = os.environ.get("BENCH_CONTROLLERS_BEFORE")
    if before:
        repeats = os.environ.get("BENCH_CONTROLLERS_REPEATS", "2")
        if not repeats.isdigit() or int(repeats) < 1:
            raise ValueError(f"BENCH_CONTROLLERS_REPEATS={repeats!r}: must be a whole number >= 1")
        before_and_after(before, int(repeats))
        return
    reference = load_reference(reference_path(SCENARIO), period=0.001)
    print(f"controller step time on {SCENARIO} replay ({reference.sample_count} steps), ms: mean median p99 max")
    print(f"{'controller':14s} {'set-up':>27s} {'solve':>27s} {'total':>27s}  CPU mean | paper avg (peak)")
    solver_counts = {}
    for name in CONTROLLERS:
        setup, solve, total, cpu, counts = replay(name, reference)
        print(
            f"{name:14s} {statistics(setup):>27s} {statistics(solve):>27s} {statistics(total):>27s} "
            f"  {np.mean(cpu):6.3f} | {PAPER_AVERAGE_MS[name]:.1f} ({PAPER_PEAK_MS[name]:.1f})"
        )
        if "shortcut_solves" in counts:
            solver_counts[name] = (
                f"{counts['shortcut_solves']} by the active-set shortcut, {counts['solver_solves']} by proxsuite"
            )
    for name, counts in solver_counts.items():
        print(f"{name:14s} QPs: {counts}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"peak RSS {peak:.0f} MB")


if __name__ == "__main__":
    main()
