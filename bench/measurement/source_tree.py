"""A call made with the project's packages imported from another source tree (``git archive`` of a commit).

Run in a fresh process (``bench.measurement.child_process``): the tree goes first on ``sys.path``,
so ``control``, ``planning``, ``robot``, ``qp`` and ``sim`` come from it, while ``bench`` (already
imported, as this module's package) stays this tree's, with the same measuring code for both.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path
from typing import Any

PROJECT_PACKAGES = ("control", "planning", "robot", "qp", "sim", "pipelines")


def call_in_tree(tree: str | None, module: str, function: str, *arguments: Any) -> Any:
    """``module.function(*arguments)`` with the project's packages from ``tree`` (None: this tree)."""
    if tree is not None:
        root = Path(tree).resolve()
        missing = [name for name in PROJECT_PACKAGES[:5] if not (root / name / "__init__.py").is_file()]
        if missing:
            raise FileNotFoundError(f"{root}: not a talos-wbc source tree (no package {', '.join(missing)})")
        loaded = [name for name in PROJECT_PACKAGES if name in sys.modules]
        if loaded:
            raise RuntimeError(f"project packages imported before the tree was set: {', '.join(loaded)}")
        sys.path.insert(0, str(root))
    return getattr(importlib.import_module(module), function)(*arguments)
