"""Closed-loop speed: real-time factor of each controller walking walk20 in the Exudyn plant.

One full walk20 run (10.49 s simulated at the 1 ms control period) per
controller and per Exudyn thread count (``PlantSettings.threads`` 1 and 2; the
results do not depend on it beyond round-off), each in a fresh child process so
that its peak resident memory is its own. Reported per run: status, real-time
factor (simulated s per wall s; >= 1 is real time) and per CPU second of the
process, the wall time per control period (ms) of the controller, of the rest of
the Python side (sensing, fall checks, logging, the channels derived after the
loop) and of Exudyn, Newton iterations per integrator step, Jacobian updates,
and peak RSS (MiB). Issue #4's goal: a factor of at least 1.

``BENCH_CLOSED_LOOP_THREADS`` (e.g. ``1``) restricts the thread counts,
``BENCH_CLOSED_LOOP_CONTROLLERS`` (comma-separated) the controllers.
"""

from __future__ import annotations

import os

from bench.measurement.child_process import in_fresh_process
from bench.measurement.peak_memory import peak_resident_mib

SCENARIO = "walk20"
CONTROLLERS = ("ik", "tsid-position", "tsid-torque")
THREADS = (1, 2)


def _one_run(controller: str, threads: int) -> dict:
    from pipelines.runs.simulation import simulate

    log = simulate(SCENARIO, controller, progress=False, threads=threads)
    metadata = dict(log.metadata)
    metadata["peak_rss_mib"] = peak_resident_mib()
    return metadata


def measure(controller: str, threads: int) -> dict:
    return in_fresh_process(_one_run, controller, threads)


def _row(controller: str, threads: int, m: dict) -> str:
    periods = max(m["simulated_time"] / m["control_period"], 1.0)
    per_period = [
        m["controller_wall_time"],
        m["python_wall_time"] - m["controller_wall_time"],
        m["exudyn_wall_time"],
    ]
    split = "  ".join(f"{1e3 * value / periods:6.3f}" for value in per_period)
    return (
        f"{controller:<14} {threads:>7d}  {m['status']:<10} {m['real_time_factor']:5.2f}  {m['cpu_real_time_factor']:7.2f}"
        f"  {split}  {m['newton_iterations_per_step']:6.2f}  {m['jacobian_updates']:5d}  {m['peak_rss_mib']:7.0f}"
    )


def main() -> None:
    threads = tuple(int(t) for t in os.environ.get("BENCH_CLOSED_LOOP_THREADS", ",".join(map(str, THREADS))).split(","))
    controllers = tuple(os.environ.get("BENCH_CLOSED_LOOP_CONTROLLERS", ",".join(CONTROLLERS)).split(","))
    print(f"closed loop on {SCENARIO}, one full run each (child processes); load {os.getloadavg()[0]:.1f}")
    header = (
        f"{'controller':<14} {'threads':>7}  {'status':<10} {'RTF':>5}  {'CPU RTF':>7}  "
        f"{'ctrl':>6}  {'python':>6}  {'Exudyn':>6}  {'Newton':>6}  {'Jac':>5}  {'RSS MiB':>7}"
    )
    print(header)
    print("-" * len(header))
    for controller in controllers:
        for count in threads:
            print(_row(controller, count, measure(controller, count)), flush=True)
    print(
        "RTF: simulated s per wall s (>= 1: real time); CPU RTF: per CPU s of the run; ctrl / python / Exudyn: wall ms per "
        "1 ms control period; Newton: iterations per integrator step; Jac: Jacobian updates; RSS: peak of one run"
    )


if __name__ == "__main__":
    main()
