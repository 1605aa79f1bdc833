"""``talos-wbc simulate``: user errors end in one line naming the file, field or option, exit status 2."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from pipelines.cli import main
from planning.reference import reference_path

REPOSITORY = Path(__file__).resolve().parents[3]


def talos_wbc(*arguments: str, cwd: Path = REPOSITORY, pythonpath: tuple[Path, ...] = ()) -> subprocess.CompletedProcess:
    """``python -m pipelines ARGUMENTS`` in a child process (the package and ``pythonpath`` importable)."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(str(p) for p in (*pythonpath, REPOSITORY)))
    return subprocess.run(
        [sys.executable, "-m", "pipelines", *arguments], cwd=cwd, env=env, capture_output=True, text=True, timeout=900
    )


def test_a_truncated_reference_is_one_line_naming_the_file(tmp_path):
    truncated = tmp_path / "walk20.npz"
    truncated.write_bytes(reference_path("walk20").read_bytes()[:20000])
    result = talos_wbc("simulate", "walk20", "--controller", "ik", "--reference", str(truncated), "--quiet")
    assert result.returncode == 2
    assert "Traceback" not in result.stderr + result.stdout
    assert result.stderr.strip().splitlines() == [f"talos-wbc simulate: {truncated}: unreadable or truncated archive (File is not a zip file)"]


@pytest.mark.parametrize(
    "setting, named",
    [
        ("no_such_key=1", "no_such_key"),  # neither simulator nor controller setting
        ("spectral_radius=1.5", "PlantSettings.spectral_radius"),
        ("integrator_step=3e-4", "PlantSettings.integrator_step"),
        ("friction=-0.2", "ContactParameters.friction"),
        ("spheres_per_edge=2.5", "ContactParameters.spheres_per_edge"),
        ("preload=3", "ContactParameters.preload"),
        ("base_tilt_max=4", "FallThresholds.base_tilt_max"),
    ],
)
def test_a_bad_set_value_is_one_line_naming_the_field(capsys, setting, named):
    code = main(["simulate", "walk20", "--controller", "ik", "--duration", "0.01", "--quiet", "--set", setting])
    captured = capsys.readouterr()
    assert code == 2
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and named in lines[0] and lines[0].startswith("talos-wbc simulate: ")
    assert captured.out == ""


@pytest.mark.parametrize(
    "controller, named",
    [
        ("iik", "unknown controller 'iik'"),
        ("no_such_package.module:make_controller", "cannot import module 'no_such_package.module'"),
        ("control.registry:no_such_factory", "has no attribute 'no_such_factory'"),
        ("not_controllers:make_nothing", "is not a controller (missing name, mode, last_timing, info, reset, step"),
        ("not_controllers:make_hovering", "mode 'hover' is not one of position, torque"),
        ("not_controllers:NOT_CALLABLE", "'NOT_CALLABLE' is not callable"),
        ("control.registry:", "expected MODULE:FACTORY"),
    ],
)
def test_an_unusable_controller_is_one_line_naming_it(capsys, monkeypatch, tmp_path, controller, named):
    (tmp_path / "not_controllers.py").write_text(
        "from control.controllers.standing_controller import StandingController\n"
        "NOT_CALLABLE = 3\n"
        "def make_nothing(robot, scenario=None):\n    return object()\n"
        "def make_hovering(robot, scenario=None):\n"
        "    controller = StandingController(robot)\n    controller.mode = 'hover'\n    return controller\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    code = main(["simulate", "walk20", "--controller", controller, "--quiet"])
    lines = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and named in lines[0], lines


def test_simulate_refuses_a_missing_reference_file_in_one_line(tmp_path, capsys):
    assert main(["simulate", "walk20", "--controller", "ik", "--reference", str(tmp_path / "none.npz"), "--quiet"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("talos-wbc simulate:") and "none.npz" in lines[0]


def _stderr_lines(captured) -> list[str]:
    return captured.err.strip().splitlines()


@pytest.mark.parametrize(
    "arguments, line",
    [
        (["--duration", "1e9"], "talos-wbc simulate: --duration: must be a finite number above 0 s, at most 300 s; got 1e+09"),
        (["--duration", "nan"], "talos-wbc simulate: --duration: must be a finite number above 0 s, at most 300 s; got nan"),
        (["--duration", "0"], "talos-wbc simulate: --duration: must be a finite number above 0 s, at most 300 s; got 0"),
        (["--duration", "-2"], "talos-wbc simulate: --duration: must be a finite number above 0 s, at most 300 s; got -2"),
        (["--duration", "75"], "talos-wbc simulate: --duration: 75 s is more than the reference's 10.49 s plus 60 s"),
        (["--mode", "torque"], "talos-wbc simulate: --mode: controller 'ik' rejects the overrides: "),
        (["--set", "=3"], "talos-wbc simulate: --set expects KEY=VALUE, got '=3'"),
    ],
)
def test_values_beyond_their_limits_are_refused_before_the_run_and_write_nothing(capsys, tmp_path, arguments, line):
    output = tmp_path / "runs" / "x.npz"
    code = main(["simulate", "walk20", "--controller", "ik", "--quiet", "--output", str(output), *arguments])
    captured = capsys.readouterr()
    assert code == 2 and captured.out == ""
    lines = _stderr_lines(captured)
    assert len(lines) == 1 and lines[0].startswith(line), lines
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize(
    "make, output, named",
    [
        (lambda t: (t / "run.npz").mkdir(), "run.npz", "run.npz is a directory; a file is expected"),
        (lambda t: (t / "notes.txt").write_text("mine"), "notes.txt/run.npz", "notes.txt is a file, not a directory"),
    ],
)
def test_an_output_that_cannot_be_written_is_refused_before_the_run(capsys, tmp_path, make, output, named):
    make(tmp_path)
    before = sorted((p.name, p.is_dir()) for p in tmp_path.rglob("*"))
    assert main(["simulate", "standing", "--controller", "stand", "--output", str(tmp_path / output)]) == 2
    captured = capsys.readouterr()
    lines = _stderr_lines(captured)
    assert len(lines) == 1 and lines[0].startswith("talos-wbc simulate: --output: ") and named in lines[0], lines
    assert "simulating" not in captured.err  # refused before the run started
    assert sorted((p.name, p.is_dir()) for p in tmp_path.rglob("*")) == before
    assert not (tmp_path / "notes.txt").is_file() or (tmp_path / "notes.txt").read_text() == "mine"


def test_a_run_that_ends_early_saves_its_log_and_says_so_in_one_line(capsys, monkeypatch, tmp_path):
    (tmp_path / "failing_controller.py").write_text(
        "from control.controllers.standing_controller import StandingController\n"
        "class Failing(StandingController):\n"
        "    def __init__(self, robot):\n"
        "        super().__init__(robot)\n"
        "        self.name = 'failing'\n"
        "    def step(self, time, state, index):\n"
        "        if index >= 20:\n"
        "            raise RuntimeError('gave up')\n"
        "        return super().step(time, state, index)\n"
        "def make(robot, scenario=None):\n    return Failing(robot)\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    output = tmp_path / "failing.npz"
    code = main(["simulate", "standing", "--controller", "failing_controller:make", "--duration", "0.1", "--quiet",
                 "--output", str(output)])
    lines = _stderr_lines(capsys.readouterr())
    assert code == 1 and len(lines) == 1, lines
    assert lines[0].startswith("talos-wbc simulate: standing / failing_controller:make: controller_error: t = 0.020 s")
    assert "gave up" in lines[0] and lines[0].endswith(f"; log {output}")
    from sim.run_log import load_run_log

    log = load_run_log(output)
    assert log.status == "controller_error" and len(log.time) == 21  # samples 0..20, the 20th without a command
    assert sorted(p.name for p in tmp_path.iterdir() if p.suffix == ".npz") == ["failing.npz"]


def test_ctrl_c_saves_the_log_so_far_marked_interrupted_and_exits_130(tmp_path):
    """SIGINT to ``talos-wbc simulate`` once the run is past 1 s of its 5 s."""
    import signal
    import time

    from sim.run_log import load_run_log

    output = tmp_path / "X.npz"
    env = dict(os.environ, PYTHONPATH=str(REPOSITORY))
    process = subprocess.Popen(
        [sys.executable, "-m", "pipelines", "simulate", "walk20", "--controller", "tsid-torque", "--duration", "5",
         "--output", str(output)],
        cwd=REPOSITORY, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        # a shell's background job starts with SIGINT ignored, which Python then keeps: the test restores it
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    progress = []
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:  # the first progress line: the loop is running, 1 s simulated
        line = process.stderr.readline()
        progress.append(line)
        if "t =" in line or not line:
            break
    time.sleep(0.3)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=300)
    lines = [line for line in ("".join(progress) + err).splitlines() if line]
    assert process.returncode == 130, lines
    assert "Traceback" not in err and [line for line in lines if line.startswith("talos-wbc")] == lines[-1:]
    log = load_run_log(output)
    samples = len(log.time)
    assert log.status == "interrupted" and 1000 < samples < 5001
    assert lines[-1] == (
        f"talos-wbc simulate: walk20 / tsid-torque: interrupted at t = {log.metadata['event_time']:.3f} s; "
        f"the log of the {samples} samples simulated is in {output}"
    )
    assert log.metadata["event_time"] == pytest.approx(log.time[-1], abs=1e-9)
    assert log.time[-1] == pytest.approx(1e-3 * (samples - 1), abs=1e-9)  # every sample up to the interrupt
    assert [p.name for p in tmp_path.iterdir()] == ["X.npz"]  # no temporary left
    assert "interrupted" in out


@pytest.mark.parametrize(
    "scenario, controller, mode, expected",
    [
        ("walk20", "ik", None, "runs/walk20/ik.npz"),
        ("walk20", "tsid-torque", "position", "runs/walk20/tsid-torque-position.npz"),
        ("/elsewhere/stairs.toml", "ik", None, "runs/stairs/ik.npz"),
        ("../scenarios/walk20", "my.pkg:make", None, "runs/walk20/my.pkg-make.npz"),  # never above runs/
    ],
)
def test_the_default_output_stays_under_runs(scenario, controller, mode, expected):
    from pipelines.commands.simulate import default_output

    assert default_output(scenario, controller, mode) == Path(expected)
