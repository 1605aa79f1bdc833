"""Simulator speed: real-time factor of standing, position and torque mode, at 1 kHz.

For each mode, ``RUNS`` runs of ``DURATION`` s of the standing controller on
flat ground, each in a fresh child process (so that its peak resident memory
is its own). Reported: the median real-time factor (simulated s per wall s)
with its range, the median share of wall time spent in Exudyn (integration,
contact), in the Python controller and in the rest of the Python side
(sensing, logging, fall checks), the integrator's Newton iterations per step,
and the peak RSS of a run. Optional variants (``BENCH_SIMULATOR_VARIANTS=1``)
repeat the torque-mode run with other integrator settings.
"""

from __future__ import annotations

import multiprocessing
import os
import statistics

from bench.measurement.peak_memory import peak_resident_mib

DURATION = 3.0  # s of standing
RUNS = 3
VARIANTS = {
    "Newton tol 1e-3": {"newton_relative_tolerance": 1e-3},
    "Newton tol 1e-8": {"newton_relative_tolerance": 1e-8},
    "full Newton": {"modified_newton": False},
    "rho_inf 0.6": {"spectral_radius": 0.6},
    "8 spheres per sole": {"spheres_per_edge": 3},
    "range-checked Exudyn": {"checked_exudyn": True},
}


def _one_run(mode: str, plant_overrides: dict) -> dict:
    plant_overrides = dict(plant_overrides)
    if plant_overrides.pop("checked_exudyn", False):  # before the first import of Exudyn in this child
        os.environ["TALOS_WBC_EXUDYN_CHECKED"] = "1"
    from control.controllers.standing_controller import StandingController
    from robot import load_talos
    from sim.closed_loop import ClosedLoopSettings, run_closed_loop
    from sim.plant.talos_plant import PlantSettings
    from planning.standing_reference import standing_reference
    from sim.standing_stance import flat_ground_stance
    from sim.plant.terrain_contact import ContactParameters

    robot = load_talos()
    stance = flat_ground_stance(robot)
    reference = standing_reference(robot, stance.q, DURATION)
    contact_names = {"spheres_per_edge", "sphere_damping", "sphere_stiffness", "friction_regularization"}
    contact = {key: value for key, value in plant_overrides.items() if key in contact_names}
    plant = {key: value for key, value in plant_overrides.items() if key not in contact_names}
    settings = ClosedLoopSettings(plant=PlantSettings(contact=ContactParameters(**contact), **plant))
    log = run_closed_loop(stance.scenario(), reference, StandingController(robot, mode), settings, robot=robot)
    metadata = dict(log.metadata)
    metadata["peak_rss_mib"] = peak_resident_mib()
    return metadata


def measure(mode: str, plant_overrides: dict | None = None, runs: int = RUNS) -> dict:
    context = multiprocessing.get_context("spawn")
    results = []
    for _ in range(runs):
        with context.Pool(1) as pool:
            results.append(pool.apply(_one_run, (mode, plant_overrides or {})))
    if any(r["status"] != "completed" for r in results):
        raise RuntimeError(f"{mode}: a standing run did not complete: {[r['message'] for r in results]}")
    factors = [r["real_time_factor"] for r in results]
    cpu_factors = [r["cpu_real_time_factor"] for r in results]

    def share(key: str) -> float:
        return statistics.median(r[key] / r["wall_time"] for r in results)

    return {
        "factor": statistics.median(factors),
        "cpu_factor": statistics.median(cpu_factors),
        "low": min(factors),
        "high": max(factors),
        "exudyn": share("exudyn_wall_time"),
        "controller": share("controller_wall_time"),
        "python": statistics.median((r["python_wall_time"] - r["controller_wall_time"]) / r["wall_time"] for r in results),
        "newton": statistics.median(r["newton_iterations_per_step"] for r in results),
        "jacobians": statistics.median(r["jacobian_updates"] for r in results),
        "rss": max(r["peak_rss_mib"] for r in results),
    }


def _row(label: str, result: dict) -> str:
    return (
        f"{label:<24} {result['factor']:5.2f}  [{result['low']:.2f}-{result['high']:.2f}]  {result['cpu_factor']:6.2f}"
        f"  {100 * result['exudyn']:6.1f}%  {100 * result['controller']:6.1f}%  {100 * result['python']:6.1f}%"
        f"  {result['newton']:6.2f}  {result['jacobians']:4.0f}  {result['rss']:7.0f}"
    )


def main() -> None:
    load = os.getloadavg()[0]
    print(f"standing on flat ground, {DURATION:.0f} s at 1 kHz, median of {RUNS} runs (child processes); load {load:.1f}")
    header = f"{'run':<24} {'RTF':>5}  {'range':<11}  {'CPU RTF':>6}  {'Exudyn':>7}  {'control':>7}  {'python':>7}  {'Newton':>6}  {'Jac':>4}  {'RSS MiB':>7}"
    print(header)
    print("-" * len(header))
    for mode in ("position", "torque"):
        print(_row(f"{mode} mode", measure(mode)), flush=True)
    if os.environ.get("BENCH_SIMULATOR_VARIANTS"):
        for label, overrides in VARIANTS.items():
            for mode in ("position", "torque"):
                print(_row(f"{mode[:3]}, {label}", measure(mode, overrides, runs=1)), flush=True)
    print(
        "RTF: simulated s per wall s; CPU RTF: per CPU s of the run (what a free core gives); shares of wall time; Newton: iterations per integrator step; "
        "Jac: Jacobian updates per run; RSS: peak of one run"
    )


if __name__ == "__main__":
    main()
