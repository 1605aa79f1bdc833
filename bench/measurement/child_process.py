"""One call in a fresh spawned Python process, so that its imports, caches and peak memory are its own."""

from __future__ import annotations

import multiprocessing
from typing import Any, Callable


def in_fresh_process(function: Callable[..., Any], *arguments: Any) -> Any:
    """``function(*arguments)`` run in a new spawned child process (picklable, module-level), its result returned."""
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        return pool.apply(function, arguments)
