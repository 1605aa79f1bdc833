"""Numpy ``.npz`` archives with a JSON metadata entry, written atomically, read with errors naming the file.

References (``planning.reference``) and run logs (``sim.run_log``) are both such
archives: named arrays plus one ``metadata`` entry holding a JSON object. Writing
goes to ``NAME.partial.npz`` then renames it over the target, so a reader never
sees half a file; reading turns every failure (missing, truncated, not a zip,
no or bad metadata) into the caller's domain error with the file's path.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import Any, Callable

import numpy as np

METADATA_KEY = "metadata"


def write_archive(path: Path, arrays: dict[str, np.ndarray], metadata: dict[str, Any]) -> None:
    """Write ``arrays`` and ``metadata`` to ``path`` atomically (compressed)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(path.name + ".partial.npz")
    np.savez_compressed(temporary, **{METADATA_KEY: np.array(json.dumps(metadata, sort_keys=True))}, **arrays)
    temporary.replace(path)


def read_archive(path: Path, error: Callable[[Path, str], Exception], what: str) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Arrays and metadata of the archive at ``path``; failures raise ``error(path, problem)``."""
    if not path.is_file():
        raise error(path, f"no such {what}")
    try:
        with np.load(path, allow_pickle=False) as archive:
            arrays = {key: archive[key] for key in archive.files}
    except (zipfile.BadZipFile, OSError, ValueError, EOFError, KeyError) as failure:
        raise error(path, f"unreadable or truncated archive ({failure})") from failure
    if METADATA_KEY not in arrays:
        raise error(path, f"missing field '{METADATA_KEY}'")
    try:
        metadata = json.loads(str(arrays.pop(METADATA_KEY)))
    except json.JSONDecodeError as failure:
        raise error(path, f"metadata is not valid JSON ({failure})") from failure
    return arrays, metadata
