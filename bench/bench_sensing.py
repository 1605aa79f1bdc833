"""Sensing and estimation cost per control period, and the memory of a run with each back end of the chain.

The sensing chain (``sim.sensing.chain.SensingChain``) runs its period in numpy (the closed loop's
default) or, with ``--set sensing.compiled=true``, as the numba kernels of ``sim.sensing.compiled_chain``;
both equal the clear one-object-per-sensor form the tests hold them to (``tests/sim/sensing/``).

Part 1 (this process): one ``sense`` call (encoders, IMU, F/T, the 50-channel
Butterworth bank, base estimator, wrenches back to the world, CoPs and ZMP) of each
back end on a consistent standing measurement (both soles loaded), for the ``estimated``
and ``noisy`` profiles, beside the plant's own ``TalosPlant.measure`` (the
ground-truth sensing every run pays): medians of 7 batches of 1000 calls, the batches
of all five interleaved, in wall ms and in thread CPU ms (what a dedicated core
would take on a shared machine), and the CPU ratio to ``measure``. The goal:
under 0.05 ms a period. Also the compiled kernel's start-up in this process (import
numba, load or compile the kernel).

Part 2 (one child process per run, one after the other): a 2 s walk20 run of TSID
torque with ``ideal`` sensing and with ``estimated`` sensing through each back end: the
chain's wall and thread CPU ms per period measured in the loop (``sensing_wall_time``,
``sensing_cpu_time``; means over the run, cold caches between periods), the median
call's thread CPU, the Python side per period and the peak resident memory (MiB) of
each run.
"""

from __future__ import annotations

import os
import statistics
import time
from pathlib import Path

from bench.measurement.child_process import in_fresh_process
from bench.measurement.peak_memory import peak_resident_mib

BATCHES = 7
CALLS = 1000
RUN_DURATION = 2.0  # s of walk20


def _median_ms(functions: dict) -> dict[str, tuple[float, float]]:
    """Median (wall ms, thread CPU ms) per call of each function, their batches interleaved."""
    for function in functions.values():
        for _ in range(100):
            function()
    wall = {name: [] for name in functions}
    cpu = {name: [] for name in functions}
    for _ in range(BATCHES):
        for name, function in functions.items():
            start, start_cpu = time.perf_counter(), time.thread_time()
            for _ in range(CALLS):
                function()
            wall[name].append((time.perf_counter() - start) / CALLS * 1e3)
            cpu[name].append((time.thread_time() - start_cpu) / CALLS * 1e3)
    return {name: (statistics.median(wall[name]), statistics.median(cpu[name])) for name in functions}


def per_call_costs() -> tuple[dict[str, tuple[float, float]], str]:
    import dataclasses

    import numpy as np

    from planning.standing_reference import standing_reference  # noqa: F401 - the plant's usual stack
    from robot.constants import GRAVITY_VECTOR
    from robot.talos import load_talos
    from sim.plant.talos_plant import TalosPlant
    from sim.sensing.chain import SensingChain
    from sim.sensing.settings import SENSING_PROFILES
    from sim.standing_stance import flat_ground_stance

    robot = load_talos()
    stance = flat_ground_stance(robot)
    plant = TalosPlant(robot, tuple(stance.scenario().surfaces), stance.q, np.zeros(robot.nv), "torque")
    truth = plant.measure(0.0)
    for foot, force in (("left", 440.0), ("right", 445.0)):  # loaded soles, as when standing
        rotation = plant.data.oMf[robot.feet[foot].sole_frame_id].rotation
        truth.wrenches[foot] = np.concatenate([rotation @ [0.0, 0.0, force], np.zeros(3)])
    cached = any(Path(__file__).resolve().parents[1].glob("sim/sensing/__pycache__/compiled_chain.*.nbi"))
    start, start_cpu = time.perf_counter(), time.thread_time()
    first = SensingChain(robot, dataclasses.replace(SENSING_PROFILES["noisy"], compiled=True), 1e-3, GRAVITY_VECTOR, 1.0)
    first.reset(truth, plant.data)
    first.sense(truth, plant.data)
    startup = (f"compiled kernel start-up in this process (import numba, "
               f"{'load the cached kernel' if cached else 'compile the kernel: no cache yet'}): "
               f"{time.perf_counter() - start:.2f} s wall, {time.thread_time() - start_cpu:.2f} s CPU")
    back_ends = {"numpy": False, "compiled numba": True}
    functions = {"plant measure (truth)": lambda: plant.measure(0.0)}
    for name in ("estimated", "noisy"):
        for label, compiled in back_ends.items():
            settings = dataclasses.replace(SENSING_PROFILES[name], compiled=compiled)
            chain = SensingChain(robot, settings, 1e-3, GRAVITY_VECTOR, 1.0)
            chain.reset(truth, plant.data)
            functions[f"{label} ({name})"] = (lambda chain=chain: chain.sense(truth, plant.data))
    return _median_ms(functions), startup


def _timed(chain_type, calls: list):
    """``chain_type`` whose every ``sense`` call appends its thread CPU (ns) to ``calls``."""

    class TimedChain(chain_type):
        def sense(self, *arguments):
            start = time.thread_time_ns()
            sensed = super().sense(*arguments)
            calls.append(time.thread_time_ns() - start)
            return sensed

    return TimedChain


def _one_run(sensing: str, back_end: str) -> dict:
    import sys

    from pipelines.runs.simulation import simulate
    from sim.sensing.settings import sensing_profile

    calls = []  # thread CPU (ns) of every sense call in the loop
    overrides = {}
    if sensing_profile(sensing).estimate:
        import sim.sensing.chain

        sim.sensing.chain.SensingChain = _timed(sim.sensing.chain.SensingChain, calls)  # this child only
        if back_end == "compiled":
            overrides["sensing.compiled"] = True
    log = simulate("walk20", "tsid-torque", progress=False, duration=RUN_DURATION, sensing=sensing, **overrides)
    metadata = dict(log.metadata)
    metadata["peak_rss_mib"] = peak_resident_mib()
    metadata["sense_cpu_median_ms"] = statistics.median(calls) / 1e6 if calls else 0.0
    metadata["numba_loaded"] = "numba" in sys.modules
    return metadata


def run_costs(sensing: str, back_end: str = "numpy") -> dict:
    return in_fresh_process(_one_run, sensing, back_end)


def main() -> None:
    print(f"sensing and estimation per control period; load {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    costs, startup = per_call_costs()
    truth = costs["plant measure (truth)"]
    print(f"{'per call':<28} {'wall ms':>9} {'CPU ms':>9}  {'x measure (CPU)':>15}")
    for name, (wall, cpu) in costs.items():
        print(f"{name:<28} {wall:9.4f} {cpu:9.4f}  {cpu / truth[1]:15.2f}")
    for name in ("estimated", "noisy"):
        numpy_cpu = costs[f"numpy ({name})"][1]
        for label in ("numpy", "compiled numba"):
            cpu = costs[f"{label} ({name})"][1]
            print(f"{label} ({name}): {cpu / numpy_cpu:.3f} of numpy (CPU); goal 0.05 ms: "
                  f"{'met' if cpu < 0.05 else f'not met (x{cpu / 0.05:.1f})'}")
    print(startup)
    print(f"\nwalk20 / tsid-torque, {RUN_DURATION:.0f} s runs (one child process each, one after the other)")
    header = (f"{'sensing':<26} {'status':<10} {'sensing ms':>10} {'sensing CPU':>11} {'median CPU':>10} "
              f"{'python ms':>9} {'RTF':>5} {'RSS MiB':>7} {'numba':>5}")
    print(header)
    print("-" * len(header))
    for label, sensing, back_end in (("ideal", "ideal", "-"), ("estimated, numpy", "estimated", "numpy"),
                                     ("estimated, compiled numba", "estimated", "compiled")):
        m = run_costs(sensing, back_end)
        periods = max(m["simulated_time"] / m["control_period"], 1.0)
        print(
            f"{label:<26} {m['status']:<10} {1e3 * m.get('sensing_wall_time', 0.0) / periods:10.4f} "
            f"{1e3 * m.get('sensing_cpu_time', 0.0) / periods:11.4f} {m['sense_cpu_median_ms']:10.4f} "
            f"{1e3 * (m['python_wall_time'] - m['controller_wall_time']) / periods:9.4f} "
            f"{m['real_time_factor']:5.2f} {m['peak_rss_mib']:7.0f} {'yes' if m['numba_loaded'] else 'no':>5}",
            flush=True,
        )
    print("sensing ms / CPU: the sensing chain's wall / thread CPU time per 1 ms period in the loop (mean); median CPU: "
          "the median sense call's thread CPU in the loop; python ms: the Python side besides the controller; RSS: peak "
          "resident memory of one run; numba: whether the run's process imported it")
    print(f"load at the end {' '.join(f'{x:.1f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
