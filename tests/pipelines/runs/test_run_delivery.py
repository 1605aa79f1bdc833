"""A campaign whose Dask worker does not see the client's run store: the logs come back through Dask.

The scheduler and the worker are separate ``dask`` processes started in a directory of their own, with
their own TMPDIR. The worker's preload installs an audit hook that refuses every file operation under
the client's store (``open``, ``os.mkdir``, ``os.rename``, ``os.replace``, ``os.remove``, listings), so the
store is absent from its view as on another machine.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import campaign_stand_in as stand_in
from pipelines.runs.campaign import execute_run, run_campaign
from pipelines.runs.run_cache import RunSpec, RunStore
from pipelines.runs.run_delivery import DeliveredRun, StoreProbe

TESTS = Path(__file__).resolve().parents[2]
SPECS = tuple(RunSpec(s, c, 1.0) for s in ("walk20", "stairs") for c in ("ik", "tsid-torque"))

BLINDFOLD = textwrap.dedent('''
    """Worker preload: the directory named by TALOS_WBC_HIDDEN_STORE does not exist for this process."""
    import os
    import sys

    HIDDEN = os.path.realpath(os.environ["TALOS_WBC_HIDDEN_STORE"])
    EVENTS = {"open", "os.mkdir", "os.rename", "os.replace", "os.remove", "os.rmdir", "os.listdir",
              "os.scandir", "os.chmod", "os.truncate", "os.utime", "shutil.copyfile"}


    def _refuse(event, arguments):
        if event not in EVENTS or not arguments or not isinstance(arguments[0], (str, bytes, os.PathLike)):
            return
        path = os.path.realpath(os.fsdecode(arguments[0]))
        if path == HIDDEN or path.startswith(HIDDEN + os.sep):
            raise FileNotFoundError(2, "not visible from this worker", path)


    sys.addaudithook(_refuse)
''')


@pytest.fixture
def blind_worker(tmp_path):
    """(scheduler address, client store): a scheduler and a worker that cannot see the store."""
    store = tmp_path / "client" / "runs"  # made by the stand-in's set-up
    store.parent.mkdir()
    elsewhere = tmp_path / "worker_home"
    (elsewhere / "tmp").mkdir(parents=True)
    (elsewhere / "blindfold.py").write_text(BLINDFOLD)
    environment = {**os.environ, "TMPDIR": str(elsewhere / "tmp"), "TALOS_WBC_HIDDEN_STORE": str(store),
                   # the project before tests/ (whose pipelines/ folder would shadow the package), then the stand-in
                   "PYTHONPATH": os.pathsep.join(filter(None, [str(TESTS.parent), str(TESTS),
                                                               os.environ.get("PYTHONPATH")]))}
    scheduler_file = elsewhere / "scheduler.json"
    processes = [subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--scheduler-file", str(scheduler_file),
         "--host", "127.0.0.1", "--port", "0", "--no-dashboard"],
        cwd=elsewhere, env=environment, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.is_file() and time.monotonic() < deadline:
            time.sleep(0.2)
        assert scheduler_file.is_file(), "the scheduler did not start"
        processes.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", "--scheduler-file", str(scheduler_file),
             "--nworkers", "1", "--nthreads", "1", "--no-dashboard", "--memory-limit", "1GiB",
             "--local-directory", str(elsewhere / "tmp"), "--preload", str(elsewhere / "blindfold.py")],
            cwd=elsewhere, env=environment, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        import json

        from distributed import Client

        address = json.loads(scheduler_file.read_text())["address"]
        with Client(address, timeout="30s") as client:
            client.wait_for_workers(1, timeout=60)
        yield address, store, elsewhere
    finally:
        for process in reversed(processes):
            process.terminate()
        for process in processes:
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()


def test_a_worker_that_cannot_see_the_store_sends_every_log_back(blind_worker, tmp_path, monkeypatch):
    from distributed import Client

    address, store, elsewhere = blind_worker
    runs_directory, setup = stand_in.stand_in_campaign(tmp_path / "client", TESTS, monkeypatch)
    assert runs_directory == store
    # The control: the task that writes into the store fails on this worker, so the store is hidden from it.
    probe = StoreProbe.create(RunStore(store))
    try:
        with Client(address, timeout="30s") as client:
            assert client.submit(probe.visible, pure=False).result() is False
            with pytest.raises(FileNotFoundError, match="not visible from this worker"):
                client.submit(execute_run, SPECS[0], _inputs(setup)[SPECS[0].name], str(store),
                              setup.simulate, pure=False).result()
            delivered = client.submit(execute_run, SPECS[0], _inputs(setup)[SPECS[0].name], str(store),
                                      setup.simulate, probe, pure=False).result()
            assert isinstance(delivered, DeliveredRun) and delivered.data[:2] == b"PK"  # an npz (zip) file
    finally:
        probe.remove()
    lines: list[str] = []
    result = run_campaign(SPECS, setup, scheduler_address=address, report=lines.append)
    assert not result.failed and len(result.computed) == len(SPECS)
    runs = RunStore(store)
    from pipelines.runs.campaign import run_inputs

    inputs = run_inputs(SPECS, setup)
    for spec in SPECS:
        assert runs.is_done(spec, inputs[spec.name].key)  # filed by the client, hash-checked
        assert result.outcomes[spec.name].log_path == str(runs.log_path(spec))
    assert not list(store.glob(".*")), "no temporary and no probe left in the store"
    assert not any((elsewhere / "tmp").glob("talos-wbc-run-*")), "the worker left no log behind"
    # The next campaign finds every run in the store and computes none.
    again = run_campaign(SPECS, setup, scheduler_address=address, report=lines.append)
    assert len(again.cached) == len(SPECS) and not again.computed


def _inputs(setup):
    from pipelines.runs.campaign import run_inputs

    for scenario in {spec.scenario for spec in SPECS}:
        setup.plan(scenario)
    return run_inputs(SPECS, setup)
