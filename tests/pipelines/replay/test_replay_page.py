"""The replay page in a real browser: headless Chromium (Debian's package) driven by Playwright.

The input is a real closed-loop run: 1 s of the IK controller on walk20 (initial
double support and the start of the first step), simulated in the test. The
page must make no network request, last the run's simulated time, place each
link where pinocchio's forward kinematics of the logged q puts it, and show
the robot's pixels. ``make`` installs Chromium when it is absent; this test is
never skipped.
"""

import io

import numpy as np
import pinocchio as pin
import pytest
from PIL import Image

from pipelines.replay.replay_file import write_replay
from pipelines.replay.page import _hex
from pipelines.replay.scene import RUN_COLOURS, ReplaySettings
from replay_browser import open_replay
from robot.talos import load_talos
from sim.run_log import load_run_log

pytestmark = pytest.mark.slow  # a closed-loop run and a browser

FPS = 30.0
LINKS = ("base_link", "leg_left_6_link", "leg_right_6_link", "arm_left_7_link", "head_2_link", "torso_2_link")
TRANSLATION_TOLERANCE = 1e-4  # m
ROTATION_TOLERANCE = 1e-4  # float32 quaternions in the page


@pytest.fixture(scope="module")
def walk_log(tmp_path_factory):
    from pipelines.runs.simulation import simulate

    path = tmp_path_factory.mktemp("replay") / "walk20__ik.npz"
    log = simulate("walk20", "ik", log_path=path, duration=1.0, progress=False)
    assert log.status == "completed", log.metadata["message"]
    return path


def _forward_kinematics(q: np.ndarray, link: str) -> pin.SE3:
    robot = load_talos()
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return data.oMf[robot.model.getFrameId(link)]


def _robot_pixels(replay, robot_path: str) -> int:
    """Pixels that change when the robot is hidden."""
    shown = np.asarray(Image.open(io.BytesIO(replay.screenshot())).convert("RGB"), dtype=int)
    replay.evaluate("(path) => { window.replay.node(path).visible = false; }", robot_path)
    hidden = np.asarray(Image.open(io.BytesIO(replay.screenshot())).convert("RGB"), dtype=int)
    replay.evaluate("(path) => { window.replay.node(path).visible = true; }", robot_path)
    return int((np.abs(shown - hidden).max(axis=2) > 30).sum())


def test_replay_of_a_real_run_plays_offline_for_its_duration_at_the_logged_kinematics(walk_log, tmp_path):
    log = load_run_log(walk_log)
    html = write_replay([walk_log], tmp_path / "walk.html", ReplaySettings(fps=FPS))
    with open_replay(html) as replay:
        assert replay.requests and replay.requests[0] == html.resolve().as_uri()
        assert replay.remote_requests == []
        simulated = log.time[-1] - log.time[0]
        assert simulated == pytest.approx(log.metadata["simulated_time"])
        assert abs(replay.duration - simulated) <= 1.0 / FPS
        times = replay.frame_times("/runs/0/robot/base_link")
        assert len(times) == int(simulated * FPS) + 1
        for frame in (7, 16, len(times) - 1):
            replay.seek(float(times[frame]))
            sample = int(np.argmin(np.abs(log.time - log.time[0] - times[frame])))
            assert abs(log.time[sample] - log.time[0] - times[frame]) <= 0.0005
            q = log["q"][sample]
            for link in LINKS:
                page = replay.world_transform(f"/runs/0/robot/{link}")
                expected = _forward_kinematics(q, link)
                assert np.abs(page[:3, 3] - expected.translation).max() < TRANSLATION_TOLERANCE, (frame, link)
                assert np.abs(page[:3, :3] - expected.rotation).max() < ROTATION_TOLERANCE, (frame, link)
            com = replay.world_transform("/runs/0/com")[:3, 3]
            assert np.abs(com - log["com"][sample]).max() < TRANSLATION_TOLERANCE
        # The time shown is the simulated time of the last logged instant.
        label = replay.evaluate("() => document.getElementById('replay-time').textContent")
        assert label.startswith(f"t = {log.time[-1]:.3f} s")
        # The page's own controls: the scrubber seeks (and shows the simulated time), play runs, pause stops.
        replay.page.fill("#replay-scrub", "0.5")
        assert replay.evaluate("() => document.getElementById('replay-time').textContent").startswith("t = 0.500 s")
        base = replay.world_transform("/runs/0/robot/base_link")
        np.testing.assert_allclose(base[:3, 3], log["q"][500, :3], atol=TRANSLATION_TOLERANCE)
        # Slowed down a hundredfold, so the 0.5 s left last 50 s of wall time: on a loaded machine a
        # SwiftShader frame, and with it Playwright's click, can take seconds, and a replay that reaches
        # its end pauses and rewinds by itself, after which the click would start it again.
        replay.evaluate("() => { viewer.animator.mixer.timeScale = 0.01; }")
        replay.page.click("#replay-play")
        replay.page.wait_for_function("() => viewer.animator.time > 0.505", timeout=60_000)
        replay.page.click("#replay-play")
        paused = replay.evaluate("() => [viewer.animator.playing, viewer.animator.time]")
        replay.page.wait_for_timeout(300)
        assert paused[0] is False, f"still playing at t = {paused[1]:.4f} s"
        assert 0.505 < paused[1] < 1.0 and replay.evaluate("() => viewer.animator.time") == paused[1]
        replay.seek(float(times[16]))
        replay.screenshot(tmp_path / "walk.png")
        assert _robot_pixels(replay, "/runs/0/robot") > 0.01 * 800 * 600


def test_a_run_that_fell_is_shown_to_its_last_logged_instant(tmp_path):
    """A real fall: the standing controller pushed sideways by 900 N for 0.3 s."""
    from control.registry import make_controller
    from planning.standing_reference import standing_reference
    from sim.closed_loop import ClosedLoopSettings, Push, run_closed_loop
    from sim.standing_stance import flat_ground_stance

    robot = load_talos()
    stance = flat_ground_stance(robot)
    settings = ClosedLoopSettings(duration=2.0, pushes=(Push(0.5, 0.3, (0.0, 900.0, 0.0)),))
    reference = standing_reference(robot, stance.q, 2.0, settings.plant.control_period, scenario="standing")
    log = run_closed_loop(stance.scenario(), reference, make_controller("stand", robot, scenario="standing"), settings, robot=robot)
    assert log.status == "fell" and log.time[-1] < 1.5
    log.metadata.update(scenario="standing", controller="stand")
    log.save(tmp_path / "fall.npz")
    html = write_replay([tmp_path / "fall.npz"], tmp_path / "fall.html", ReplaySettings(fps=FPS))
    with open_replay(html) as replay:
        assert abs(replay.duration - log.time[-1]) <= 1.0 / FPS
        times = replay.frame_times("/runs/0/robot/base_link")
        assert times[-1] == pytest.approx(log.time[-1], abs=1e-6)
        replay.seek(float(times[-1]))
        for link in ("base_link", "head_2_link"):
            page = replay.world_transform(f"/runs/0/robot/{link}")
            expected = _forward_kinematics(log["q"][-1], link)
            assert np.abs(page[:3, 3] - expected.translation).max() < TRANSLATION_TOLERANCE
        legend = replay.evaluate("() => document.getElementById('replay-legend').textContent")
        assert "fell" in legend and log.metadata["message"] in legend


def test_overlaid_runs_each_have_their_own_colour_and_configuration(walk_log, tmp_path, synthetic_run_log):
    robot = load_talos()
    other = synthetic_run_log(duration=0.6, scenario="walk20", controller="tsid-torque")
    q = np.tile(robot.half_sitting, (len(other.time), 1))
    q[:, 1] += 0.6  # beside the first robot
    other.channels["q"] = q
    other.save(tmp_path / "walk20__tsid-torque.npz")
    html = write_replay([walk_log, tmp_path / "walk20__tsid-torque.npz"], tmp_path / "both.html")
    log = load_run_log(walk_log)
    with open_replay(html) as replay:
        assert replay.remote_requests == []
        assert abs(replay.duration - (log.time[-1] - log.time[0])) <= 1.0 / FPS  # the longer run
        replay.seek(0.3)
        page = replay.world_transform("/runs/1/robot/base_link")
        np.testing.assert_allclose(page[:3, 3], _forward_kinematics(q[300], "base_link").translation, atol=1e-4)
        colours = [
            replay.evaluate(
                "(path) => window.replay.node(path).children[0].material.color.getHex()",
                f"/runs/{k}/robot/base_link/base_link_0",
            )
            for k in (0, 1)
        ]
        assert colours == [_hex(RUN_COLOURS[0]), _hex(RUN_COLOURS[1])]
        assert _robot_pixels(replay, "/runs/1/robot") > 0.002 * 800 * 600
