"""Where the plant's time goes: the cost of one Newton residual and one Jacobian, and how many a walk needs.

The implicit generalised-alpha step solves the residual r(x) = 0 of the tree's coordinates (38, or 42 with
PAL's flexible hips) by modified Newton: each iteration costs one residual, and a Jacobian (numerical, about
one residual per coordinate and more) is recomputed only when the iteration contracts too slowly or fails, a
failed step being halved. So the plant's CPU per simulated second is about

    (residuals / s) x t_residual + (Jacobians / s) x t_jacobian

and this part measures both factors, one at a time:

1. ``t_residual`` and ``t_jacobian`` (ms, median of batches of calls through Exudyn's solver) of each
   profile's plant standing on flat ground, with the soles' ``GeneralContact`` active and with it switched
   off: what the contact's eight sphere markers on the kinematic tree cost per call;
2. walk20 with IK on ``ideal`` (the controller that makes the plant work hardest): Newton iterations and
   Jacobians per simulated second at the contact's friction regularisation ``v_reg`` (m/s; regularised
   Coulomb friction is linear in the slip below it and saturates above: a kink at ``v_reg``), the default
   0.001 and the smoother 0.003 and 0.01, beside the change of the run's tracking and energy metrics, which
   is the price of that lever (one child process per run, one Exudyn thread).

``BENCH_PLANT_WALK=0`` skips the walks (part 2).
"""

from __future__ import annotations

import os
import statistics
import time

from bench.measurement.child_process import in_fresh_process

SCENARIO = "walk20"
PROFILES = ("ideal", "paper", "talos")
REGULARISATIONS = (0.001, 0.003, 0.01)  # m/s, the first the default (sim.plant.terrain_contact)
BATCH, BATCHES = 100, 7  # calls per timed batch, batches per median
# Metrics of the walk compared across the regularisations (pipelines.evaluation.metrics.run_summary)
COMPARED = {
    "CoM error x (mm, mean)": lambda s: 1e3 * s.tracking["com"].axes["x"].average,
    "left sole x (mm, mean)": lambda s: 1e3 * s.tracking["left_foot"].axes["x"].average,
    "ZMP error x (mm, mean)": lambda s: 1e3 * s.zmp_error.axes["x"].average,
    "E_m (J)": lambda s: s.work.mechanical_work,
    "C_et": lambda s: s.work.energetic_cost_of_transport,
}


def _median_ms(function) -> float:
    function()
    batches = []
    for _ in range(BATCHES):
        start = time.perf_counter()
        for _ in range(BATCH):
            function()
        batches.append((time.perf_counter() - start) / BATCH)
    return 1e3 * statistics.median(batches)


def _call_costs(profile: str) -> dict:
    import numpy as np

    from robot.talos import load_talos
    from sim.plant.talos_plant import TalosPlant
    from sim.profiles import profile_settings
    from sim.standing_stance import flat_ground_stance

    robot = load_talos()
    stance = flat_ground_stance(robot)
    settings = profile_settings(profile).plant
    plant = TalosPlant(robot, tuple(stance.scenario().surfaces), stance.q, np.zeros(robot.nv), "torque", settings)
    solver, system, simulation = plant.solver, plant.mbs, plant.simulation_settings
    solver.InitializeSolver(system, simulation)
    contact = system.GetGeneralContact(0)
    costs = {"coordinates": solver.GetODE2size()}
    for active in (True, False):
        contact.isActive = active
        label = "contact" if active else "no contact"
        costs[f"residual, {label}"] = _median_ms(lambda: solver.ComputeNewtonResidual(system, simulation))
        costs[f"Jacobian, {label}"] = _median_ms(lambda: solver.ComputeNewtonJacobian(system, simulation))
    contact.isActive = True
    return costs


def _walk(regularisation: float) -> dict:
    from pipelines.evaluation.metrics.run_summary import summarize
    from pipelines.runs.simulation import simulate

    log = simulate(SCENARIO, "ik", progress=False, **{"plant.contact.friction_regularization": regularisation})
    summary = summarize(log)
    metadata = log.metadata
    simulated = metadata["simulated_time"]
    return {
        "status": metadata["status"],
        "cpu": metadata["cpu_time"] / simulated,
        "exudyn": metadata["exudyn_wall_time"] / simulated,
        "residuals": metadata["newton_iterations_per_step"] * metadata["integrator_steps"] / simulated,
        "jacobians": metadata["jacobian_updates"] / simulated,
        "steps": metadata["integrator_steps"] / simulated,
        "metrics": {name: get(summary) for name, get in COMPARED.items()},
    }


def main() -> None:
    print(f"the plant's Newton residual and Jacobian (ms per call, median of {BATCHES} x {BATCH}), standing on flat "
          f"ground; load {os.getloadavg()[0]:.1f}")
    header = ["residual, contact", "residual, no contact", "Jacobian, contact", "Jacobian, no contact"]
    print(f"{'profile':<8} {'coords':>6}  " + "  ".join(f"{name:>20}" for name in header))
    for profile in PROFILES:
        costs = in_fresh_process(_call_costs, profile)
        print(f"{profile:<8} {costs['coordinates']:>6d}  " + "  ".join(f"{costs[name]:20.3f}" for name in header))
    if os.environ.get("BENCH_PLANT_WALK", "1") == "0":
        return
    print(f"\n{SCENARIO}, ik, ideal, by the contact's friction regularisation v_reg (m/s); per simulated s: CPU s, "
          f"Exudyn wall s, residuals, Jacobians, integrator steps; then the metrics")
    runs = {value: in_fresh_process(_walk, value) for value in REGULARISATIONS}
    base = runs[REGULARISATIONS[0]]
    print(f"{'v_reg':>6} {'status':<10} {'CPU':>5} {'Exudyn':>6} {'resid.':>6} {'Jac.':>5} {'steps':>5}  "
          + "  ".join(f"{name:>22}" for name in COMPARED))
    for value, run in runs.items():
        cells = []
        for name in COMPARED:
            ours, reference = run["metrics"][name], base["metrics"][name]
            change = 100.0 * (ours - reference) / abs(reference) if reference else float("nan")
            cells.append(f"{ours:11.4g} ({change:+6.1f}%)")
        print(f"{value:>6g} {run['status']:<10} {run['cpu']:5.2f} {run['exudyn']:6.2f} {run['residuals']:6.0f} "
              f"{run['jacobians']:5.0f} {run['steps']:5.0f}  " + "  ".join(f"{cell:>22}" for cell in cells))


if __name__ == "__main__":
    main()
