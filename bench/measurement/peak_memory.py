"""Peak resident memory of the current process, in MiB.

Read from ``VmHWM`` in ``/proc/self/status``: the kernel keeps it per address
space, so it starts afresh when a spawned child process executes Python.
``getrusage``'s ``ru_maxrss`` survives that exec, and a benchmark's child
would report its parent's peak instead of its own.
"""

from __future__ import annotations

import resource
from pathlib import Path

STATUS = Path("/proc/self/status")


def peak_resident_mib() -> float:
    """This process's peak resident set size (MiB); ``ru_maxrss`` where /proc is missing."""
    try:
        for line in STATUS.read_text().splitlines():
            if line.startswith("VmHWM:"):
                return float(line.split()[1]) / 1024.0  # kB
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
