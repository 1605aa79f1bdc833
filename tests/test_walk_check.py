"""Closed loop in the Exudyn plant (issue 4 acceptance): standing 5 s, walk20, walk60.

Each case is one real simulation (about 15-35 s of wall time each on this
machine; about 3 minutes in all). ``python -m control.walk_check`` prints the
same checks.
"""

import numpy as np
import pytest

from control.walk_check import COM_ERROR_LIMIT, LANDING_ERROR_LIMIT, evaluate, landing_errors, run_check
from sim.run_log import RunLog


def test_landing_errors_are_measured_after_each_planned_touch_down():
    time = np.arange(0.0, 1.0, 0.001)
    channels = {"time": time}
    for foot, offset in (("left", 0.01), ("right", 0.03)):
        channels[f"{foot}_position"] = np.tile([offset, 0.0, 0.0], (len(time), 1))
        channels[f"{foot}_position_reference"] = np.zeros((len(time), 3))
    channels["com"] = np.zeros((len(time), 3))
    channels["com_reference"] = np.tile([0.0, 0.0, 0.002], (len(time), 1))
    log = RunLog(channels, {"status": "completed", "scenario": "x", "controller": "y", "simulated_time": 1.0})
    intervals = {"left": np.array([[0.0, 0.3], [0.5, 1.0]]), "right": np.array([[0.0, 0.2], [0.95, 1.0]])}
    assert landing_errors(log, intervals) == pytest.approx([0.01])  # the right touch-down at 0.95 s is too late
    check = evaluate(log, intervals)
    assert check.mean_com_error == pytest.approx(0.002)
    assert check.passed
    log.metadata["status"] = "fell"
    assert not evaluate(log, intervals).passed


@pytest.mark.parametrize("controller", ["ik", "tsid-position", "tsid-torque"])
def test_standing_five_seconds(controller):
    check = run_check("standing", controller, duration=5.0)
    assert check.status == "completed", check.line()
    assert check.simulated_time == pytest.approx(5.0, abs=2e-3)
    assert check.mean_com_error < COM_ERROR_LIMIT, check.line()


@pytest.mark.parametrize(
    "scenario, controller",
    [
        ("walk20", "ik"),
        ("walk20", "tsid-position"),
        ("walk20", "tsid-torque"),
        ("walk60", "tsid-torque"),
    ],
)
def test_walks_without_falling_on_plan(scenario, controller):
    check = run_check(scenario, controller)
    assert check.status == "completed", check.line()
    assert check.mean_com_error < COM_ERROR_LIMIT, check.line()
    assert check.landing_errors and max(check.landing_errors) < LANDING_ERROR_LIMIT, check.line()
