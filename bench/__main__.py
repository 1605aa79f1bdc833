"""Run every benchmark module (``bench/bench_*.py``) in this process, one after the other."""

from __future__ import annotations

import importlib
import pkgutil
import sys
import time
from pathlib import Path


def main() -> int:
    directory = Path(__file__).resolve().parent
    names = sorted(info.name for info in pkgutil.iter_modules([str(directory)]) if info.name.startswith("bench_"))
    selected = sys.argv[1:]
    failures = 0
    for name in names:
        if selected and name not in selected and name.removeprefix("bench_") not in selected:
            continue
        module = importlib.import_module(f"bench.{name}")
        print(f"== {name} ==", flush=True)
        start = time.perf_counter()
        try:
            module.main()
        except Exception as error:  # noqa: BLE001 - one broken benchmark must not hide the others
            failures += 1
            print(f"{name} failed: {type(error).__name__}: {error}", flush=True)
        print(f"({name}: {time.perf_counter() - start:.1f} s)\n", flush=True)
    return 1 if failures else 0


if __name__ == "__main__":
    raise SystemExit(main())
