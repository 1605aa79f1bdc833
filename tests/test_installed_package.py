"""The package installed as a user installs it: ``pip install .`` (not editable) into a fresh venv.

The installed ``talos-wbc`` must find its scenarios and references (package data, ``data/``) from any
working directory, and every module of the installed packages must import with only the declared
dependencies present (an undeclared import fails here, not on a user's machine).
"""

from __future__ import annotations

import shutil
import subprocess
import venv
from pathlib import Path

import pytest

REPOSITORY = Path(__file__).resolve().parents[1]
COPY_SKIPS = (".git", ".venv", ".venv-peer", "build", "*.egg-info", "__pycache__", ".mypy_cache")
GENERATED = ("runs", "results")  # the top level's run stores and reports, not the packages of those names
PACKAGES = ("robot", "qp", "planning", "control", "sim", "pipelines", "data")

IMPORT_EVERY_MODULE = """
import importlib, pkgutil, sys
failed = []
for name in sys.argv[1:]:
    package = importlib.import_module(name)
    for module in pkgutil.walk_packages(package.__path__, name + "."):
        if module.name.endswith(".__main__"):  # runs the command line when imported
            continue
        try:
            importlib.import_module(module.name)
        except ImportError as error:
            failed.append(f"{module.name}: {error}")
print(importlib.import_module("planning").__file__)
print("\\n".join(failed))
sys.exit(1 if failed else 0)
"""


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """The ``bin`` directory of a fresh venv with the repository installed non-editable."""
    root = tmp_path_factory.mktemp("installed")
    venv.create(root / "venv", with_pip=True)
    bin_directory = root / "venv" / "bin"
    source = root / "source"  # a copy: setuptools writes build/ and *.egg-info beside the sources it builds
    skip = shutil.ignore_patterns(*COPY_SKIPS)

    def ignore(directory: str, names: list[str]) -> set[str]:
        top = {name for name in names if name in GENERATED} if Path(directory) == REPOSITORY else set()
        return set(skip(directory, names)) | top

    shutil.copytree(REPOSITORY, source, ignore=ignore)
    result = subprocess.run([str(bin_directory / "pip"), "install", "--quiet", str(source)],
                            capture_output=True, text=True, timeout=1200)
    assert result.returncode == 0, result.stderr[-3000:]
    return bin_directory


@pytest.mark.slow  # a fresh venv and a full install (about a minute with pip's cache)
def test_every_module_imports_with_the_declared_dependencies_only(installed, tmp_path):
    result = subprocess.run([str(installed / "python"), "-c", IMPORT_EVERY_MODULE, *PACKAGES],
                            capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    location = Path(result.stdout.splitlines()[0]).resolve()
    assert location.is_relative_to(installed.parent)  # the installed copy, not the checkout or its source copy


@pytest.mark.slow
def test_plan_and_simulate_from_another_directory(installed, tmp_path):
    command = str(installed / "talos-wbc")
    plan = subprocess.run([command, "plan", "walk20"], capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert plan.returncode == 0, plan.stderr
    assert plan.stdout.startswith("walk20: ")
    simulate = subprocess.run([command, "simulate", "walk20", "--controller", "tsid-torque", "--duration", "1", "--quiet"],
                              capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert simulate.returncode == 0, simulate.stderr
    assert "completed; 1.00 s simulated" in simulate.stdout
    assert (tmp_path / "runs" / "walk20" / "tsid-torque.npz").is_file()
