"""The reproduction campaign: every run of the plan (``pipelines.runs.campaign_plan``) as an independent Dask task.

Cache. A run is identified by the SHA-256 of its inputs and is skipped when the
run store already holds it (``pipelines.runs.run_cache``: ``RunSpec``, ``RunInputs``,
``RunStore``); an interrupted campaign resumes where it stopped.

Execution. Each scenario's reference is brought up to date by a ``talos-wbc plan`` task (which
replans a reference not planned from the scenario's file as it is now) and its runs are
submitted as soon as it is ready; when that planning fails, an existing reference is used only
if it was planned from the scenario's file as it is now. Runs go to a ``distributed`` cluster
(``pipelines.runs.cluster``): a ``LocalCluster`` of single-threaded worker processes by
default, or an existing scheduler given by address. Dask priorities (higher first): the
plans, then each controller's ``campaign_priority`` (``control.registry``: the cheapest
controllers first, so that an interrupted or time-boxed campaign holds as many finished runs
as possible). A task's return value is a few bytes and its product is on disk, so a killed
worker loses only the run it was computing: Dask reschedules that one task, and a task that
Dask re-runs after its result was already written finds it in the cache and returns at once
(no run is ever computed twice). A run that comes back ``interrupted`` (Ctrl-C inside it) is
never recorded: its task raises KeyboardInterrupt and the next campaign computes it again;
every other status (``too_slow`` and ``controller_error`` included) is the run's result and
is cached under its key, which holds the budgets that decided it. A worker that does not see the
client's store (another machine, a container) sends the log back through Dask instead and the client
files it (``pipelines.runs.run_delivery``).

Ctrl-C (``KeyboardInterrupt`` in the driver): the pending tasks are cancelled, the cluster is
closed, the temporaries its workers left in the store are removed (a local cluster only: an
external scheduler's workers may still be writing theirs) and ``CampaignInterrupted`` is raised.
Every run recorded before is complete (log renamed into place, then its manifest), so the next
campaign computes only the runs that were not.
"""

from __future__ import annotations

import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from control.registry import campaign_priority
from pipelines.runs.cluster import DEFAULT_WORKER_MEMORY, DEFAULT_WORKERS, ClusterError, dask_client, running_count
from pipelines.runs.run_delivery import DeliveredRun, StoreProbe, file_delivered, simulate_for_delivery, simulate_into
from pipelines.runs.run_cache import (
    RunCacheError,
    RunInputs,
    RunSpec,
    RunStore,
    code_version,
    controller_settings,
    file_sha256,
    sensing_settings,
    simulator_settings,
)

PROGRESS_INTERVAL = 10.0  # s between progress lines when nothing completes
PLAN_PRIORITY = 10  # above every controller's campaign_priority


class CampaignError(RuntimeError):
    """The campaign cannot start or finish (missing reference, unreachable scheduler, failed runs)."""


class CampaignInterrupted(KeyboardInterrupt):
    """Ctrl-C during the campaign, after its clean-up (module docstring); counts the runs finished."""

    def __init__(self, finished: int, total: int):
        super().__init__(f"interrupted with {finished} of {total} runs finished")
        self.finished = finished
        self.total = total


@dataclass(frozen=True)
class RunOutcome:
    """What a campaign task returns (small: the log itself stays on disk)."""

    name: str
    key: str
    status: str  # the run log's status, or "failed" when the task raised
    computed: bool  # False when the cache already held the run
    log_path: str
    wall_time: float  # s spent in this task
    message: str = ""


@dataclass
class CampaignResult:
    """Outcomes of every run of a campaign."""

    outcomes: dict[str, RunOutcome] = field(default_factory=dict)
    wall_time: float = 0.0

    @property
    def failed(self) -> list[RunOutcome]:
        return [o for o in self.outcomes.values() if o.status == "failed"]

    @property
    def computed(self) -> list[RunOutcome]:
        return [o for o in self.outcomes.values() if o.computed]

    @property
    def cached(self) -> list[RunOutcome]:
        return [o for o in self.outcomes.values() if not o.computed and o.status != "failed"]


def default_simulate(scenario: str, controller: str, **keywords):
    """``pipelines.runs.simulation.simulate``, imported on the worker."""
    from pipelines.runs.simulation import simulate

    return simulate(scenario, controller, **keywords)


def execute_run(spec: RunSpec, inputs: RunInputs, directory: str, simulate: Callable = default_simulate,
                probe: StoreProbe | None = None) -> RunOutcome | DeliveredRun:
    """The Dask task: simulate one run unless the store already holds it; a worker that does not see the store
    (``probe``) returns the log instead."""
    if probe is not None and not probe.visible():
        return simulate_for_delivery(spec, simulate)
    store = RunStore(directory)
    key = inputs.key
    start = time.perf_counter()
    if store.is_done(spec, key):
        manifest = store.manifest(spec) or {}
        return RunOutcome(spec.name, key, manifest.get("status", "completed"), False, str(store.log_path(spec)), 0.0)
    store.folder(spec).mkdir(parents=True, exist_ok=True)
    # A unique name: a duplicate execution (a worker wrongly presumed dead) cannot clobber a half-written file.
    temporary = store.folder(spec) / f".{spec.name}.{uuid.uuid4().hex}.npz"
    try:
        log = simulate_into(spec, temporary, simulate)
        elapsed = time.perf_counter() - start
        store.record(spec, inputs, temporary, log.status, elapsed)
    finally:
        temporary.unlink(missing_ok=True)
    return RunOutcome(spec.name, key, log.status, True, str(store.log_path(spec)), elapsed, str(log.metadata.get("message", "")))


def default_plan(scenario: str) -> None:
    """Plan a scenario's reference through the ``talos-wbc plan`` stage (cached there)."""
    from pipelines.cli import main

    code = main(["plan", scenario])
    if code != 0:
        raise CampaignError(f"talos-wbc plan {scenario} exited with {code}")


def default_reference_path(scenario: str) -> Path:
    from planning.reference import reference_path

    return reference_path(scenario)


def default_reference_problem(scenario: str, path: Path) -> str | None:
    """Why the reference at ``path`` cannot be replayed on ``scenario`` (unreadable, planned for another scenario
    or from another version of its file), or None when it can."""
    from planning.reference import ReferenceError, load_reference
    from planning.reference_cache import check_reference_source
    from planning.scenarios.scenario import ScenarioError, load_scenario

    try:
        check_reference_source(load_reference(path), load_scenario(scenario), path)
    except (ReferenceError, ScenarioError) as error:
        return str(error)
    return None


@dataclass
class CampaignSetup:
    """Where runs are stored and how their inputs are found (injected by tests)."""

    directory: Path
    simulate: Callable = default_simulate
    plan: Callable[[str], None] = default_plan
    reference_path: Callable[[str], Path] = default_reference_path
    reference_problem: Callable[[str, Path], str | None] = default_reference_problem  # (scenario, path)
    code_version: Callable[[], str] = code_version
    controller_settings: Callable[..., dict] = controller_settings  # (controller, scenario, estimated_state)
    simulator_settings: Callable[[str], dict] = simulator_settings  # (profile)


def run_inputs(specs: tuple[RunSpec, ...], setup: CampaignSetup) -> dict[str, RunInputs]:
    """The cache key inputs of every run (references must exist)."""
    version = setup.code_version()
    try:
        simulators = {profile: setup.simulator_settings(profile) for profile in sorted({s.profile for s in specs})}
        sensing = {(s.sensing, s.profile): sensing_settings(s.sensing, s.profile) for s in specs}
    except RunCacheError as error:
        raise CampaignError(str(error)) from error
    reference_hashes: dict[str, str] = {}
    inputs = {}
    for spec in specs:
        if spec.scenario not in reference_hashes:
            path = Path(setup.reference_path(spec.scenario))
            if not path.is_file():
                raise CampaignError(f"{path}: no reference for scenario {spec.scenario!r} (planning failed?)")
            reference_hashes[spec.scenario] = file_sha256(path)
        reads = sensing[(spec.sensing, spec.profile)]
        inputs[spec.name] = RunInputs(
            scenario=spec.scenario,
            controller=spec.controller,
            duration=spec.duration,
            reference_sha256=reference_hashes[spec.scenario],
            # a controller reading the sensing chain may use retuned gains (control.gains)
            controller_settings=setup.controller_settings(spec.controller, spec.scenario, estimated_state=reads["estimate"]),
            simulator_settings=simulators[spec.profile],
            code_version=version,
            sensing_settings=reads,
        )
    return inputs


def run_campaign(
    specs: tuple[RunSpec, ...],
    setup: CampaignSetup,
    scheduler_address: str | None = None,
    workers: int = DEFAULT_WORKERS,
    worker_memory: str = DEFAULT_WORKER_MEMORY,
    report: Callable[[str], None] = print,
) -> CampaignResult:
    """Bring the references up to date and run every spec not in the cache, on Dask; returns every outcome.

    Each scenario's runs are submitted as soon as its reference is ready, so a
    long planning (the centroidal scenarios) does not hold back the other runs.
    """
    from distributed import wait

    start = time.perf_counter()
    names = [spec.name for spec in specs]
    if len(set(names)) != len(names):
        raise CampaignError("the campaign lists a run twice")
    store = RunStore(setup.directory)
    result = CampaignResult()
    try:
        client, cluster = dask_client(scheduler_address, workers, worker_memory)
    except ClusterError as error:
        raise CampaignError(str(error)) from error
    Path(setup.directory).mkdir(parents=True, exist_ok=True)
    probe = StoreProbe.create(store)  # read by each task: does its worker see this store?
    plans: dict[Any, str] = {}
    runs: dict[Any, tuple[RunSpec, RunInputs]] = {}
    submitted: list[tuple[RunSpec, RunInputs]] = []  # every run sent to the cluster, kept when its future is done
    interrupted = False
    try:
        scenarios = sorted({spec.scenario for spec in specs})
        report(f"campaign: {len(specs)} runs; references of {', '.join(scenarios)} (planned when missing or stale)")
        # ``talos-wbc plan`` reuses a cached reference whose inputs did not change and replans a stale one.
        plans.update({
            client.submit(setup.plan, scenario, key=f"plan-{scenario}", pure=False, priority=PLAN_PRIORITY): scenario
            for scenario in scenarios
        })
        while plans or runs:
            try:
                done, _ = wait(set(plans) | set(runs), timeout=PROGRESS_INTERVAL, return_when="FIRST_COMPLETED")
            except TimeoutError:  # nothing finished in the interval: just show progress
                done = set()
            for future in done:
                if future in plans:
                    scenario = plans.pop(future)
                    scenario_specs = tuple(spec for spec in specs if spec.scenario == scenario)
                    failure = _planning_failure(future, scenario, setup, report)
                    # Released at once: a worker lost later must not make Dask plan again (the file is what counts).
                    future.release()
                    if failure is not None:
                        report(f"campaign: {failure}")
                        for spec in scenario_specs:
                            result.outcomes[spec.name] = RunOutcome(spec.name, "", "failed", False, "", 0.0, failure)
                        continue
                    scenario_runs = _submit_runs(client, scenario_specs, setup, store, result, report, probe)
                    runs.update(scenario_runs)
                    submitted.extend(scenario_runs.values())
                else:
                    spec, inputs = runs.pop(future)
                    try:
                        outcome = future.result()
                        if isinstance(outcome, DeliveredRun):  # its worker did not see the store: filed here
                            path = file_delivered(store, spec, inputs, outcome)
                            outcome = RunOutcome(spec.name, inputs.key, outcome.status, True, str(path),
                                                 outcome.wall_time, outcome.message)
                    except Exception as error:  # noqa: BLE001 - one failed run must not stop the others
                        outcome = RunOutcome(spec.name, inputs.key, "failed", True, "", 0.0, repr(error))
                    result.outcomes[spec.name] = outcome
                    future.release()
                    report(
                        f"campaign: {spec.scenario}/{spec.controller}"
                        + (f" on {spec.profile}" if spec.profile != "ideal" else "")
                        + f" {outcome.status} in {outcome.wall_time:.0f} s"
                        + (f" ({outcome.message})" if outcome.message else "")
                    )
            running = running_count(client, {future.key for future in runs})
            report(
                f"campaign: {len(result.outcomes)} done, {running} running, "
                f"{len(specs) - len(result.outcomes) - running} left  [{time.perf_counter() - start:.0f} s]"
            )
    except KeyboardInterrupt:
        interrupted = True
        _cancel(client, list(plans) + list(runs))
    finally:
        probe.remove()
        client.close()
        if cluster is not None:
            cluster.close()
    if interrupted:
        if cluster is not None:  # its workers are gone: what they left half-written is an orphan
            for spec in specs:
                store.remove_temporaries(spec)
        # Read from the store: Ctrl-C may land after a run's future was taken and before its outcome was noted.
        stored = {name for name, outcome in result.outcomes.items() if outcome.status != "failed"}
        stored |= {spec.name for spec, inputs in submitted if store.is_done(spec, inputs.key)}
        finished = len(stored)
        report(f"campaign: interrupted; {finished} of {len(specs)} runs finished and stored, the next call runs the rest")
        raise CampaignInterrupted(finished, len(specs))
    result.wall_time = time.perf_counter() - start
    return result


def _cancel(client, futures: list) -> None:
    """Cancel the futures still pending (best effort: the cluster is closed next anyway)."""
    try:
        client.cancel(futures)
    except Exception:  # noqa: BLE001 - a scheduler already gone has nothing left to cancel
        pass


def _planning_failure(future, scenario: str, setup: CampaignSetup, report) -> str | None:
    """Why a scenario has no usable reference after its planning task, or None when it has one.

    A scenario whose planning fails keeps its existing reference file, if any, with a warning, unless
    that file was not planned for the scenario's file as it is now (``CampaignSetup.reference_problem``).
    """
    path = Path(setup.reference_path(scenario))
    try:
        future.result()
    except Exception as error:  # noqa: BLE001 - that scenario's runs are reported failed, the others go on
        if not path.is_file():
            return f"planning {scenario} failed: {error}"
        problem = setup.reference_problem(scenario, path)
        if problem is not None:
            return f"planning {scenario} failed ({error}) and the existing reference is unusable: {problem}"
        report(f"campaign: planning {scenario} failed ({error}); using the existing {path}")
    if not path.is_file():
        return f"{path}: no reference for scenario {scenario!r} after planning"
    return None


def _submit_runs(client, specs: tuple[RunSpec, ...], setup: CampaignSetup, store: RunStore, result, report,
                 probe: StoreProbe | None = None) -> dict:
    """Record the cached runs of one scenario and submit the others; returns {future: (spec, inputs)}."""
    inputs = run_inputs(specs, setup)
    submitted = {}
    for spec in specs:
        run = inputs[spec.name]
        if store.is_done(spec, run.key):
            manifest = store.manifest(spec) or {}
            result.outcomes[spec.name] = RunOutcome(
                spec.name, run.key, manifest.get("status", "completed"), False, str(store.log_path(spec)), 0.0
            )
            continue
        future = client.submit(
            execute_run, spec, run, str(setup.directory), setup.simulate, probe,
            key=f"run-{spec.name}-{run.key[:12]}", pure=False, priority=campaign_priority(spec.controller),
        )
        submitted[future] = (spec, run)
    if specs:
        report(
            f"campaign: {specs[0].scenario}: reference ready; {len(specs) - len(submitted)} runs cached, "
            f"{len(submitted)} submitted"
        )
    return submitted
