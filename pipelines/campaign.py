"""The reproduction campaign: every (scenario, controller) run as an independent Dask task.

Plan (``PAPER_CAMPAIGN``, 13 runs): the three controllers (``ik``,
``tsid-position``, ``tsid-torque``) on ``walk20``, ``walk20_fast``,
``platforms`` and ``stairs``, and ``tsid-torque`` alone on ``walk60``.

Cache. A run is identified by the SHA-256 of its inputs (``RunInputs``): the
reference file's bytes, the controller's settings, the simulator's settings,
the code version (SHA-256 of the sources that produce a run log: ``robot/``,
``planning/``, ``control/``, ``sim/`` and ``pipelines/simulate_command.py``;
the evaluation code is left out so that changing a table does not re-run the
physics) and the simulated duration. A run is done when its manifest
``NAME.json`` names the same key and the SHA-256 of its log ``NAME.npz``, and
the log's bytes still hash to it: a truncated, corrupted or stale log is
recomputed. Logs are written to a unique temporary name and renamed, then the
manifest is written the same way, so every file on disk is either complete or
absent; an interrupted campaign resumes where it stopped.

Execution. Each scenario's reference is brought up to date by a ``talos-wbc plan`` task and its
runs are submitted as soon as it is ready. Runs go to a ``distributed`` cluster: a
``LocalCluster`` of single-threaded worker processes by default (two on this
machine, 1 GiB each), or an existing scheduler given by address. A task's
return value is a few bytes and its product is on disk, so a killed worker
loses only the run it was computing: Dask reschedules that one task, and a
task that Dask re-runs after its result was already written finds it in the
cache and returns at once (no run is ever computed twice).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

PACKAGE_ROOT = Path(__file__).resolve().parent.parent
CODE_SOURCES = ("robot", "planning", "control", "sim", "pipelines/simulate_command.py")
PAPER_CONTROLLERS = ("ik", "tsid-position", "tsid-torque")
PAPER_SCENARIOS = ("walk20", "walk20_fast", "platforms", "stairs")
ENVIRONMENT_PACKAGES = ("pin", "exudyn", "proxsuite", "osqp", "casadi", "numpy", "scipy")
DEFAULT_WORKERS = 2
DEFAULT_WORKER_MEMORY = "1GiB"
PROGRESS_INTERVAL = 10.0  # s between progress lines when nothing completes
# Dask priorities (higher first): plans, then the cheapest controllers, so that an interrupted or
# time-boxed campaign holds as many finished runs as possible (TSID torque is ~10x faster than IK here).
PLAN_PRIORITY = 10
RUN_PRIORITY = {"tsid-torque": 3, "tsid-position": 2, "ik": 1}


class CampaignError(RuntimeError):
    """The campaign cannot start or finish (missing reference, unreachable scheduler, failed runs)."""


@dataclass(frozen=True)
class RunSpec:
    """One simulation of the campaign."""

    scenario: str
    controller: str
    duration: float | None = None  # s of the reference to run; None = all of it

    @property
    def name(self) -> str:
        return f"{self.scenario}__{self.controller}"


def paper_campaign(duration: Callable[[str], float | None] | None = None) -> tuple[RunSpec, ...]:
    """The paper's 13 runs; ``duration(scenario)`` shortens them (``--quick``)."""
    pairs = [(scenario, controller) for scenario in PAPER_SCENARIOS for controller in PAPER_CONTROLLERS]
    pairs.append(("walk60", "tsid-torque"))
    return tuple(RunSpec(s, c, None if duration is None else duration(s)) for s, c in pairs)


PAPER_CAMPAIGN = paper_campaign()


@dataclass(frozen=True)
class RunInputs:
    """Everything a run log depends on; its hash is the run's cache key."""

    scenario: str
    controller: str
    duration: float | None
    reference_sha256: str
    controller_settings: dict[str, Any]
    simulator_settings: dict[str, Any]
    code_version: str

    @property
    def key(self) -> str:
        text = json.dumps(dataclasses.asdict(self), sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()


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


def file_sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def code_version(root: Path = PACKAGE_ROOT, sources: tuple[str, ...] = CODE_SOURCES) -> str:
    """SHA-256 over the relative paths and bytes of the Python sources that make a run log."""
    digest = hashlib.sha256()
    for source in sources:
        path = root / source
        files = sorted(path.rglob("*.py")) if path.is_dir() else [path] if path.is_file() else []
        for file in files:
            digest.update(str(file.relative_to(root)).encode())
            digest.update(file.read_bytes())
    return digest.hexdigest()


def environment_versions() -> dict[str, str]:
    """Versions of the numerical libraries a run depends on (part of the simulator settings)."""
    from importlib import metadata

    versions = {}
    for package in ENVIRONMENT_PACKAGES:
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            versions[package] = "absent"
    return versions


def _plain(value: Any) -> Any:
    """A JSON-able view of settings dataclasses (arrays become lists)."""
    if dataclasses.is_dataclass(value):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    return value


def controller_settings(controller: str, scenario: str) -> dict[str, Any]:
    """The controller's task gains (Table I, ``control.gains``) for this scenario.

    The gains live in code, so the code version already covers them; they are
    spelled out in the key so that a manifest shows what a run used.
    """
    settings: dict[str, Any] = {"controller": controller}
    try:
        from control import gains
    except ImportError:
        return settings
    makers = {
        "ik": lambda: _for_scenario(gains.IKGains(), scenario),
        "tsid-position": lambda: gains.tsid_position_gains(scenario),
        "tsid-torque": lambda: gains.tsid_torque_gains(scenario),
    }
    maker = makers.get(controller)
    if maker is not None:
        try:
            settings["gains"] = _plain(maker())
        except (AttributeError, TypeError, ValueError):
            settings["gains"] = "unavailable"
    return settings


def _for_scenario(settings, scenario: str):
    """Settings that have rough-terrain variants pick theirs (``for_scenario``), others are returned as they are."""
    chooser = getattr(settings, "for_scenario", None)
    return chooser(scenario) if callable(chooser) else settings


def simulator_settings() -> dict[str, Any]:
    """The plant's settings (integrator, contact, servo gains), fall thresholds and library versions."""
    settings: dict[str, Any] = {"environment": environment_versions()}
    for module_name, class_name in (("sim.plant", "PlantSettings"), ("sim.fall_detection", "FallThresholds")):
        try:
            module = __import__(module_name, fromlist=[class_name])
            settings[class_name] = _plain(getattr(module, class_name)())
        except (ImportError, AttributeError, TypeError):
            settings[class_name] = "unavailable"
    return settings


class RunStore:
    """The campaign's directory: ``NAME.npz`` run logs and their ``NAME.json`` manifests."""

    def __init__(self, directory: Path | str):
        self.directory = Path(directory)

    def log_path(self, spec: RunSpec) -> Path:
        return self.directory / f"{spec.name}.npz"

    def manifest_path(self, spec: RunSpec) -> Path:
        return self.directory / f"{spec.name}.json"

    def manifest(self, spec: RunSpec) -> dict[str, Any] | None:
        try:
            return json.loads(self.manifest_path(spec).read_text())
        except (OSError, json.JSONDecodeError):
            return None

    def is_done(self, spec: RunSpec, key: str) -> bool:
        """The manifest names ``key`` and the log's bytes hash to what the manifest recorded."""
        manifest = self.manifest(spec)
        if manifest is None or manifest.get("key") != key:
            return False
        log = self.log_path(spec)
        return log.is_file() and file_sha256(log) == manifest.get("log_sha256")

    def record(self, spec: RunSpec, inputs: RunInputs, log_file: Path, status: str, wall_time: float) -> None:
        """Move a finished log into place, then write its manifest, each by an atomic rename."""
        self.directory.mkdir(parents=True, exist_ok=True)
        digest = file_sha256(log_file)
        os.replace(log_file, self.log_path(spec))
        manifest = {
            "key": inputs.key,
            "log_sha256": digest,
            "status": status,
            "wall_time": wall_time,
            "spec": dataclasses.asdict(spec),
            "inputs": dataclasses.asdict(inputs),
        }
        temporary = self.manifest_path(spec).with_name(f".{spec.name}.{uuid.uuid4().hex}.json")
        temporary.write_text(json.dumps(manifest, indent=1, sort_keys=True, default=str))
        os.replace(temporary, self.manifest_path(spec))


def default_simulate(scenario: str, controller: str, **keywords):
    """``pipelines.simulate_command.simulate``, imported on the worker."""
    from pipelines.simulate_command import simulate

    return simulate(scenario, controller, **keywords)


def execute_run(spec: RunSpec, inputs: RunInputs, directory: str, simulate: Callable = default_simulate) -> RunOutcome:
    """The Dask task: simulate one run unless the store already holds it."""
    store = RunStore(directory)
    key = inputs.key
    start = time.perf_counter()
    if store.is_done(spec, key):
        manifest = store.manifest(spec) or {}
        return RunOutcome(spec.name, key, manifest.get("status", "completed"), False, str(store.log_path(spec)), 0.0)
    store.directory.mkdir(parents=True, exist_ok=True)
    # A unique name: a duplicate execution (a worker wrongly presumed dead) cannot clobber a half-written file.
    temporary = store.directory / f".{spec.name}.{uuid.uuid4().hex}.npz"
    try:
        log = simulate(spec.scenario, spec.controller, log_path=temporary, duration=spec.duration, progress=False)
        if not temporary.is_file():
            log.save(temporary)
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


@dataclass
class CampaignSetup:
    """Where runs are stored and how their inputs are found (injected by tests)."""

    directory: Path
    simulate: Callable = default_simulate
    plan: Callable[[str], None] = default_plan
    reference_path: Callable[[str], Path] = default_reference_path
    code_version: Callable[[], str] = code_version
    controller_settings: Callable[[str, str], dict] = controller_settings
    simulator_settings: Callable[[], dict] = simulator_settings


def run_inputs(specs: tuple[RunSpec, ...], setup: CampaignSetup) -> dict[str, RunInputs]:
    """The cache key inputs of every run (references must exist)."""
    version = setup.code_version()
    simulator = setup.simulator_settings()
    reference_hashes: dict[str, str] = {}
    inputs = {}
    for spec in specs:
        if spec.scenario not in reference_hashes:
            path = Path(setup.reference_path(spec.scenario))
            if not path.is_file():
                raise CampaignError(f"{path}: no reference for scenario {spec.scenario!r} (planning failed?)")
            reference_hashes[spec.scenario] = file_sha256(path)
        inputs[spec.name] = RunInputs(
            scenario=spec.scenario,
            controller=spec.controller,
            duration=spec.duration,
            reference_sha256=reference_hashes[spec.scenario],
            controller_settings=setup.controller_settings(spec.controller, spec.scenario),
            simulator_settings=simulator,
            code_version=version,
        )
    return inputs


def _client(scheduler_address: str | None, workers: int, memory: str):
    from distributed import Client, LocalCluster

    if scheduler_address:
        try:
            return Client(scheduler_address, timeout="20s"), None
        except OSError as error:
            raise CampaignError(f"cannot reach the Dask scheduler at {scheduler_address}: {error}") from error
    import dask

    # Saturation 1.0: one task per single-threaded worker at a time, so a killed worker holds no queued run.
    with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            memory_limit=memory,
            dashboard_address=None,
        )
    return Client(cluster), cluster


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
    client, cluster = _client(scheduler_address, workers, worker_memory)
    try:
        scenarios = sorted({spec.scenario for spec in specs})
        report(f"campaign: {len(specs)} runs; references of {', '.join(scenarios)} (planned when missing or stale)")
        # ``talos-wbc plan`` reuses a cached reference whose inputs did not change and replans a stale one.
        plans = {
            client.submit(setup.plan, scenario, key=f"plan-{scenario}", pure=False, priority=PLAN_PRIORITY): scenario
            for scenario in scenarios
        }
        runs: dict[Any, tuple[RunSpec, RunInputs]] = {}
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
                    runs.update(_submit_runs(client, scenario_specs, setup, store, result, report))
                else:
                    spec, inputs = runs.pop(future)
                    try:
                        outcome = future.result()
                    except Exception as error:  # noqa: BLE001 - one failed run must not stop the others
                        outcome = RunOutcome(spec.name, inputs.key, "failed", True, "", 0.0, repr(error))
                    result.outcomes[spec.name] = outcome
                    future.release()
                    report(
                        f"campaign: {spec.scenario}/{spec.controller} {outcome.status} in {outcome.wall_time:.0f} s"
                        + (f" ({outcome.message})" if outcome.message else "")
                    )
            running = _running_count(client, {future.key for future in runs})
            report(
                f"campaign: {len(result.outcomes)} done, {running} running, "
                f"{len(specs) - len(result.outcomes) - running} left  [{time.perf_counter() - start:.0f} s]"
            )
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    result.wall_time = time.perf_counter() - start
    return result


def _planning_failure(future, scenario: str, setup: CampaignSetup, report) -> str | None:
    """Why a scenario has no usable reference after its planning task, or None when it has one.

    A scenario whose planning fails keeps its existing reference file, if any, with a warning.
    """
    path = Path(setup.reference_path(scenario))
    try:
        future.result()
    except Exception as error:  # noqa: BLE001 - that scenario's runs are reported failed, the others go on
        if not path.is_file():
            return f"planning {scenario} failed: {error}"
        report(f"campaign: planning {scenario} failed ({error}); using the existing {path}")
    if not path.is_file():
        return f"{path}: no reference for scenario {scenario!r} after planning"
    return None


def _submit_runs(client, specs: tuple[RunSpec, ...], setup: CampaignSetup, store: RunStore, result, report) -> dict:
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
            execute_run, spec, run, str(setup.directory), setup.simulate,
            key=f"run-{spec.name}-{run.key[:12]}", pure=False, priority=RUN_PRIORITY.get(spec.controller, 0),
        )
        submitted[future] = (spec, run)
    if specs:
        report(
            f"campaign: {specs[0].scenario}: reference ready; {len(specs) - len(submitted)} runs cached, "
            f"{len(submitted)} submitted"
        )
    return submitted


def _processing_keys(dask_scheduler) -> list[tuple[int, list[str]]]:
    """(threads, keys of the tasks assigned to it) of every worker."""
    return [
        (worker.nthreads, [str(task.key) for task in worker.processing])
        for worker in dask_scheduler.workers.values()
    ]


def _running_count(client, keys: set[str]) -> int:
    """How many of ``keys`` are executing now (0 when the scheduler cannot say).

    Asked of the scheduler, not the workers: a worker inside a long C++ call
    (a solver iterating) cannot answer until it returns. A worker executes at
    most one task per thread; tasks assigned beyond that wait in its queue.
    """
    try:
        workers = client.run_on_scheduler(_processing_keys)
    except Exception:  # noqa: BLE001 - progress display only
        return 0
    return sum(min(threads, sum(1 for key in assigned if key in keys)) for threads, assigned in workers)
