"""The Dask cluster the campaign and the envelope run on, and how many of their tasks are executing.

``dask_client``: a ``distributed`` client of an existing scheduler given by address, or of a
``LocalCluster`` of single-threaded worker processes (``DEFAULT_WORKERS`` on this machine,
``DEFAULT_WORKER_MEMORY`` each) with a worker saturation of 1.0, so that a worker holds one
task at a time and a killed worker loses no queued run.

``running_count``: how many of some task keys are executing now, asked of the scheduler (a
worker inside a long C++ call cannot answer until it returns); a worker executes at most one
task per thread, and tasks assigned beyond that wait in its queue.

``SyncCancelRace``: a logging filter ``dask_client`` puts on tornado's error logger. When Ctrl-C lands
in one of the client's blocking calls before ``distributed.utils.sync`` has made its future, its
cancel callback reads the unassigned variable and tornado logs that ``NameError`` with a traceback
(distributed 2026.11). The interrupt itself reaches the campaign, which stops cleanly; the filter
drops that one record, so that Ctrl-C prints no traceback.
"""

from __future__ import annotations

import logging
import traceback

DEFAULT_WORKERS = 2
DEFAULT_WORKER_MEMORY = "1GiB"


class ClusterError(RuntimeError):
    """The Dask scheduler cannot be reached."""


class SyncCancelRace(logging.Filter):
    """Drops the record of distributed's ``sync`` cancel callback failing on its unassigned future."""

    def filter(self, record: logging.LogRecord) -> bool:
        error = record.exc_info[1] if record.exc_info else None
        if not isinstance(error, NameError) or error.__traceback__ is None:
            return True
        frames = [frame.f_code for frame, _ in traceback.walk_tb(error.__traceback__)]
        return not any(code.co_name == "cancel" and code.co_filename.endswith("distributed/utils.py") for code in frames)


def _filter_sync_cancel_race() -> None:
    log = logging.getLogger("tornado.application")
    if not any(isinstance(existing, SyncCancelRace) for existing in log.filters):
        log.addFilter(SyncCancelRace())


def dask_client(scheduler_address: str | None, workers: int = DEFAULT_WORKERS, memory: str = DEFAULT_WORKER_MEMORY):
    """(client, the local cluster it owns or None for an existing scheduler)."""
    from distributed import Client, LocalCluster

    _filter_sync_cancel_race()

    if scheduler_address:
        try:
            return Client(scheduler_address, timeout="20s"), None
        except OSError as error:
            raise ClusterError(f"cannot reach the Dask scheduler at {scheduler_address}: {error}") from error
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


def _processing_keys(dask_scheduler) -> list[tuple[int, list[str]]]:
    """(threads, keys of the tasks assigned to it) of every worker."""
    return [
        (worker.nthreads, [str(task.key) for task in worker.processing])
        for worker in dask_scheduler.workers.values()
    ]


def running_count(client, keys: set[str]) -> int:
    """How many of ``keys`` are executing now (0 when the scheduler cannot say)."""
    try:
        workers = client.run_on_scheduler(_processing_keys)
    except Exception:  # noqa: BLE001 - progress display only
        return 0
    return sum(min(threads, sum(1 for key in assigned if key in keys)) for threads, assigned in workers)
