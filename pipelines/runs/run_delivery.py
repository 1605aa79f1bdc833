"""Run logs delivered through Dask, for workers that do not see the client's run store.

A campaign's workers may run on other machines or in containers that do not see the client's run
store. The client leaves a probe in the store (``StoreProbe``: a hidden file holding a random
token) and every run's task first reads it (``StoreProbe.visible``). A worker that reads the token
writes the log into the store itself (``pipelines.runs.campaign.execute_run``); one that cannot
(the file absent, unreadable or another campaign's) simulates into a temporary directory of its own
(``tempfile``: its ``TMPDIR``), returns the log's bytes (``DeliveredRun``) and leaves nothing behind;
the client files them into its store (``file_delivered``: a hidden temporary in the run's folder, then
``RunStore.record``'s atomic renames). A run log is tens of MB at most (walk60: 25 k samples), which
Dask carries as one message.

The worker finds the run's reference where its own ``talos-wbc plan`` task put it (its installation's
``data/``); the client hashes its own copy for the cache key, and the planners are deterministic, so
both are the same bytes.
"""

from __future__ import annotations

import tempfile
import time
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from pipelines.runs.run_cache import RunInputs, RunSpec, RunStore


@dataclass(frozen=True)
class StoreProbe:
    """A hidden file in the store whose token tells a worker that it sees the client's store."""

    path: str
    token: str

    @classmethod
    def create(cls, store: RunStore) -> "StoreProbe":
        token = uuid.uuid4().hex
        path = Path(store.directory) / f".campaign-probe-{token}"
        path.write_text(token)
        return cls(str(path), token)

    def visible(self) -> bool:
        try:
            return Path(self.path).read_text() == self.token
        except (OSError, UnicodeDecodeError):  # absent, unreadable, not visible from here
            return False

    def remove(self) -> None:
        Path(self.path).unlink(missing_ok=True)


@dataclass(frozen=True)
class DeliveredRun:
    """What a task returns when its worker cannot see the store: the run's log itself."""

    status: str
    wall_time: float  # s
    message: str
    data: bytes  # the log file's bytes


def simulate_into(spec: RunSpec, path: Path, simulate: Callable):
    """Simulate ``spec``'s run with its log at ``path``; an interrupted run is no result (KeyboardInterrupt)."""
    log = simulate(spec.scenario, spec.controller, log_path=path, duration=spec.duration, progress=False,
                   sensing=spec.sensing, profile=spec.profile)
    if log.status == "interrupted":  # a partial run is not a result: the next campaign computes it again
        raise KeyboardInterrupt(f"{spec.name}: {log.metadata.get('message', 'interrupted')}")
    if not path.is_file():
        log.save(path)
    return log


def simulate_for_delivery(spec: RunSpec, simulate: Callable) -> DeliveredRun:
    """One run simulated off the store, into a temporary directory of the worker's."""
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="talos-wbc-run-") as folder:
        path = Path(folder) / f"{spec.stem}.npz"
        log = simulate_into(spec, path, simulate)
        data = path.read_bytes()
    return DeliveredRun(log.status, time.perf_counter() - start, str(log.metadata.get("message", "")), data)


def file_delivered(store: RunStore, spec: RunSpec, inputs: RunInputs, run: DeliveredRun) -> Path:
    """File a delivered log into the client's store; returns its path there."""
    folder = store.folder(spec)
    folder.mkdir(parents=True, exist_ok=True)
    temporary = folder / f".{spec.name}.{uuid.uuid4().hex}.npz"
    try:
        temporary.write_bytes(run.data)
        store.record(spec, inputs, temporary, run.status, run.wall_time)
    finally:
        temporary.unlink(missing_ok=True)
    return store.log_path(spec)
