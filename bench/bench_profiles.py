"""Closed-loop cost of each plant profile: real-time factor of every controller on walk20 per profile.

One run per (profile, controller) of walk20 (``sim.profiles``: ideal, paper, talos), each
in a fresh spawned child process, one Exudyn thread. Reported: status, real-time factor
(simulated s per wall s) and per CPU second of the run (the steadier figure on a shared
machine), Newton iterations per integrator step, integrator steps, Jacobian updates, and
the ratio of the run's CPU cost (CPU s per simulated s) to ``ideal``'s for the same
controller, side by side. A run that stops early (a fall) is also compared with ``ideal`` over
the same simulated span (``ideal`` run again for that duration): standing, walking and falling
cost differently per simulated second, so only the same span compares like with like. The goal:
``talos`` costs at most 1.5x ``ideal``.

``BENCH_PROFILES_DURATION`` (s, default the whole walk, 10.49 s) shortens the runs,
``BENCH_PROFILES_CONTROLLERS`` / ``BENCH_PROFILES_NAMES`` (comma-separated) restrict them.
"""

from __future__ import annotations

import os

from bench.measurement.child_process import in_fresh_process

SCENARIO = "walk20"
CONTROLLERS = ("ik", "tsid-position", "tsid-torque")
PROFILES = ("ideal", "paper", "talos")


def _one_run(controller: str, profile: str, duration: float | None) -> dict:
    from pipelines.runs.simulation import simulate

    return dict(simulate(SCENARIO, controller, duration=duration, progress=False, profile=profile).metadata)


def measure(controller: str, profile: str, duration: float | None) -> dict:
    return in_fresh_process(_one_run, controller, profile, duration)


def _cost(metadata: dict) -> float:
    """CPU s per simulated s of a run."""
    return metadata["cpu_time"] / max(metadata["simulated_time"], 1e-9)


def main() -> None:
    text = os.environ.get("BENCH_PROFILES_DURATION")
    duration = float(text) if text else None
    controllers = tuple(os.environ.get("BENCH_PROFILES_CONTROLLERS", ",".join(CONTROLLERS)).split(","))
    profiles = tuple(os.environ.get("BENCH_PROFILES_NAMES", ",".join(PROFILES)).split(","))
    span = "the whole walk" if duration is None else f"{duration:g} s"
    print(f"plant profiles on {SCENARIO} ({span}), one run each (child processes); load {os.getloadavg()[0]:.1f}")
    header = (
        f"{'controller':<14} {'profile':<7}  {'status':<10} {'sim s':>6}  {'RTF':>5}  {'CPU RTF':>7}  {'Newton':>6}  "
        f"{'steps':>6}  {'Jac':>5}  {'CPU cost / ideal':>16}  {'same span':>9}"
    )
    print(header)
    print("-" * len(header))
    for controller in controllers:
        ideal = None
        for profile in profiles:
            m = measure(controller, profile, duration)
            cost = _cost(m)
            if profile == "ideal":
                ideal = m
            ratio = f"{cost / _cost(ideal):16.2f}" if ideal else f"{'-':>16}"
            same_span = f"{'-':>9}"
            if ideal and m["simulated_time"] < ideal["simulated_time"] - 1e-6:  # stopped early: ideal over its span
                span = measure(controller, "ideal", m["simulated_time"])
                same_span = f"{cost / _cost(span):9.2f}"
            print(
                f"{controller:<14} {profile:<7}  {m['status']:<10} {m['simulated_time']:6.2f}  {m['real_time_factor']:5.2f}  "
                f"{m['cpu_real_time_factor']:7.2f}  {m['newton_iterations_per_step']:6.2f}  {m['integrator_steps']:6d}  "
                f"{m['jacobian_updates']:5d}  {ratio}  {same_span}",
                flush=True,
            )
    print("RTF: simulated s per wall s; CPU RTF: per CPU s of the run; CPU cost / ideal: CPU s per simulated s over "
          "ideal's whole run; same span: over ideal's run of the same simulated duration (runs that stopped early)")


if __name__ == "__main__":
    main()
