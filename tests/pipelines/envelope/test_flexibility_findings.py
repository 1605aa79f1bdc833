"""Section VII's hip-flexibility claims, decided on searches with known limits along the hip axes."""

from __future__ import annotations

import pytest

from pipelines.envelope.axes import AXES, Axis
from pipelines.envelope.flexibility_findings import (
    ROBOT_HIP_COMPLIANCE, compensated_finding, disturbance_finding, flexibility_findings)
from pipelines.envelope.limit_search import LimitSearch, Trial
from pipelines.envelope.search import SearchJob

UNCOMPENSATED, COMPENSATED = AXES["hip_stiffness_uncompensated"], AXES["hip_stiffness"]


def _job(controller: str, axis: Axis, threshold: float | None, profile: str = "talos",
         finish: bool = True) -> SearchJob:
    """A search whose runs succeed up to compliance ``threshold`` (None: even the rigid run fails)."""
    search = LimitSearch(axis.easy, axis.hard, axis.tolerance)
    while (value := search.next_value()) is not None:
        ok = threshold is not None and value <= threshold
        search.record(Trial(value, ok, "" if ok else "fell"))
        if not finish and len(search.trials) == 3:
            break
    return SearchJob(profile, controller, axis, search)


def _three(axis: Axis, ik: float | None, position: float | None, torque: float | None) -> list[SearchJob]:
    return [_job("ik", axis, ik), _job("tsid-position", axis, position), _job("tsid-torque", axis, torque)]


def test_disturbance_is_reproduced_only_when_torque_control_walks_strictly_softer_hips():
    assert disturbance_finding(_three(UNCOMPENSATED, 0.2, 0.3, 0.9)).reproduced is True
    # a tie at the same bracket is no win; a position scheme ahead is a refutation
    assert disturbance_finding(_three(UNCOMPENSATED, 0.3, 0.3, 0.3)).reproduced is False
    assert disturbance_finding(_three(UNCOMPENSATED, 0.2, 1.1, 0.9)).reproduced is False
    # failing rigid goes nowhere: below any limit, and TSID torque failing rigid cannot win
    assert disturbance_finding(_three(UNCOMPENSATED, None, None, 0.1)).reproduced is True
    assert disturbance_finding(_three(UNCOMPENSATED, None, None, None)).reproduced is False
    finding = disturbance_finding(_three(UNCOMPENSATED, 0.2, None, 0.9))
    assert "TSID position fails rigid" in finding.evidence and "TSID torque 1143 N m/rad" in finding.evidence


def test_a_missing_or_unfinished_search_leaves_a_claim_undecided():
    jobs = _three(UNCOMPENSATED, 0.2, 0.3, 0.9)
    assert disturbance_finding(jobs[:2]).reproduced is None
    unfinished = jobs[:2] + [_job("tsid-torque", UNCOMPENSATED, 0.9, finish=False)]
    assert disturbance_finding(unfinished).reproduced is None
    # the hip axes belong to talos: the same searches filed under another profile decide nothing
    assert disturbance_finding(_three(UNCOMPENSATED, 0.2, 0.3, 0.9)[:2] + [
        _job("tsid-torque", UNCOMPENSATED, 0.9, profile="ideal")]).reproduced is None
    assert flexibility_findings([_job("ik", AXES["friction"], 0.6, profile="ideal")]) == []


@pytest.mark.parametrize("thresholds, expected", [
    ((2.0, 2.0, 2.0), True),  # every controller walks the softest hips
    ((0.5, 0.7, 2.0), True),  # all softer than 2200 N m/rad (c = 0.4545)
    ((0.2, 2.0, 2.0), False),  # IK fails at a value stiffer than the robot's
    ((0.47, 2.0, 2.0), None),  # IK's bracket [0.4375, 0.5] straddles c = 0.4545: not decided
])
def test_compensated_claim_is_decided_at_the_robots_stiffness(thresholds, expected):
    jobs = _three(COMPENSATED, *thresholds)
    finding = compensated_finding(jobs)
    assert finding.reproduced is expected
    ik = jobs[0].search
    if expected is None:  # the case is what its comment says
        assert ik.limit < ROBOT_HIP_COMPLIANCE < ik.failure_trial.value
