"""``talos-wbc reproduce``: bad choices, limits and outputs are one line before anything runs; Ctrl-C leaves the
store consistent and the next call computes only the runs that were not finished."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPOSITORY = Path(__file__).resolve().parents[3]
TESTS = REPOSITORY / "tests"


@pytest.mark.parametrize(
    "arguments, named",
    [
        (["--controllers", "ik,iik"], "--controllers: unknown controller 'iik'"),
        (["--scenarios", "walk20,moon"], "--scenarios: unknown scenario 'moon'"),
        (["--controllers", "no_such_module:make"], "--controllers: controller 'no_such_module:make': cannot import"),
        (["--controllers", "control.gains:IKGains"], "--controllers: controller 'control.gains:IKGains'"),
    ],
)
def test_bad_controller_or_scenario_choices_are_one_line_before_anything_runs(capsys, tmp_path, arguments, named):
    from pipelines.cli import main

    code = main(["reproduce", "--quick", "--runs", str(tmp_path / "runs"), "--output", str(tmp_path / "out"), *arguments])
    lines = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith(f"talos-wbc reproduce: {named}"), lines
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize(
    "arguments, named",
    [
        (["--profile", "ideal,gazebo"], "--profile: unknown plant profile(s) ['gazebo']"),
        (["--sensing", "blurry"], "unknown sensing profile 'blurry'"),
    ],
)
def test_bad_profile_or_sensing_choices_are_one_line(capsys, tmp_path, arguments, named):
    from pipelines.cli import main

    code = main(["reproduce", "--quick", "--runs", str(tmp_path / "runs"), "--output", str(tmp_path / "out"), *arguments])
    lines = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and named in lines[0], lines
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize(
    "arguments, line",
    [
        (["--workers", "0"], "--workers: must be at least 1; got 0"),
        (["--workers", "-3"], "--workers: must be at least 1; got -3"),
        (["--worker-memory", "lots"], "--worker-memory: expected a positive size such as 1GiB, or auto; got 'lots'"),
        (["--worker-memory", "0"], "--worker-memory: expected a positive size such as 1GiB, or auto; got '0'"),
        (["--runs", "{t}/notes.txt"], "--runs: {t}/notes.txt is a file; a directory is expected"),
        (["--output", "{t}/notes.txt/out"], "--output: {t}/notes.txt/out: {t}/notes.txt is a file, not a directory"),
    ],
)
def test_limits_and_outputs_are_one_line_before_anything_runs(capsys, tmp_path, arguments, line):
    from pipelines.cli import main

    (tmp_path / "notes.txt").write_text("mine")
    argv = ["reproduce", "--quick", "--runs", str(tmp_path / "runs"), "--output", str(tmp_path / "out")]
    assert main(argv + [a.format(t=tmp_path) for a in arguments]) == 2
    assert capsys.readouterr().err.splitlines() == [f"talos-wbc reproduce: {line.format(t=tmp_path)}"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"] and (tmp_path / "notes.txt").read_text() == "mine"


DRIVER = """\
# talos-wbc reproduce with stand-in runs of SECONDS each (tests/campaign_stand_in.py, no physics); each finished
# simulation leaves a marker computed.NAME.UUID in the store's markers/ folder.
import functools
import sys
import time
import uuid
from pathlib import Path

import campaign_stand_in as stand_in
from pipelines.runs import reproduction
from pipelines.runs.campaign import CampaignSetup

REFERENCES, SECONDS = Path(sys.argv[1]), float(sys.argv[2])


def slow_walk(scenario, controller, log_path=None, **keywords):
    time.sleep(SECONDS)
    log = stand_in.simulate_walk(scenario, controller, log_path=log_path, **keywords)
    markers = Path(log_path).parent / "markers"
    markers.mkdir(exist_ok=True)
    (markers / f"computed.{scenario}__{controller}.{uuid.uuid4().hex}").touch()
    return log


def stand_in_setup(directory):
    return CampaignSetup(directory=directory, simulate=slow_walk, plan=functools.partial(stand_in.plan, REFERENCES),
                         reference_path=lambda scenario: REFERENCES / f"{scenario}.npz", code_version=lambda: "stand-in")


if __name__ == "__main__":  # the Dask workers are spawned: they import this file without running it
    from pipelines.cli import main

    reproduction.CampaignSetup = stand_in_setup
    raise SystemExit(main(sys.argv[3:]))
"""


def _computed(runs: Path) -> list[str]:
    return sorted(marker.name.split(".")[1] for marker in (runs / "markers").glob("computed.*"))


def _finished(runs: Path) -> set[str]:
    """Runs whose manifest names a log whose bytes hash to what it recorded (``RunStore.is_done``'s test)."""
    from pipelines.runs.run_cache import file_sha256

    finished = set()
    for manifest in runs.glob("*.json"):
        if manifest.name == "stand_in.json":
            continue
        entry = json.loads(manifest.read_text())
        log = manifest.with_suffix(".npz")
        assert log.is_file() and file_sha256(log) == entry["log_sha256"], manifest  # no half-recorded run
        finished.add(manifest.stem)
    return finished


@pytest.mark.slow  # two campaigns on a local Dask cluster (about 40 s)
def test_ctrl_c_leaves_the_store_consistent_and_the_next_call_computes_only_the_rest(tmp_path):
    runs, references, results = tmp_path / "runs", tmp_path / "references", tmp_path / "results"
    runs.mkdir()
    (runs / "stand_in.json").write_text(json.dumps({"seconds": 0.0, "fallers": []}))
    (tmp_path / "driver.py").write_text(DRIVER)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(TESTS), str(REPOSITORY)]))
    command = [sys.executable, str(tmp_path / "driver.py"), str(references), "0.6",
               "reproduce", "--quick", "--workers", "1", "--runs", str(runs), "--output", str(results)]
    # a shell's background job starts with SIGINT ignored, which Python then keeps: the test restores it
    process = subprocess.Popen(command, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and len(list(runs.glob("*__*.json"))) < 3 and process.poll() is None:
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)  # mid-campaign: 3 of the 13 runs recorded, one running
    _, err = process.communicate(timeout=240)
    lines = [line for line in err.splitlines() if line.startswith("talos-wbc")]
    assert process.returncode == 130 and "Traceback" not in err, err[-3000:]
    finished = _finished(runs)
    assert 3 <= len(finished) < 13
    assert lines == [f"talos-wbc reproduce: interrupted: {len(finished)} of 13 runs are finished in {runs}; "
                     "the next call runs the rest"], err[-3000:]
    assert not [p.name for p in runs.rglob(".*")]  # no temporary of the run that was cut
    assert not results.exists()  # the report is written only after the campaign
    first = _computed(runs)
    assert set(first) >= finished and len(first) == len(set(first))  # each computed once so far
    # The next call: the runs finished before come from the store, the others are computed, once each.
    rerun = subprocess.run(command, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=240)
    assert rerun.returncode == 0, rerun.stderr[-3000:]
    computed_now = _computed(runs)
    for name in first:  # what the first call computed; what is left, the second did
        computed_now.remove(name)
    assert sorted(computed_now) == sorted(set(_finished(runs)) - finished)  # exactly the unfinished ones
    assert len(_finished(runs)) == 13
    report = (results / "report.md").read_text()
    assert f"13 runs ({13 - len(finished)} computed, {len(finished)} from the cache)" in report
