"""The report: paper layout, ``ours (paper)`` cells, figures, and findings decided on the numbers."""

import numpy as np
import pytest

from evaluation_fixtures import synthetic_run_log, walking_contacts
from pipelines.campaign import PAPER_CAMPAIGN
from pipelines.metrics.run_summary import summarize
from pipelines.report import TABLE_TITLES, cell, findings, write_report
from robot import load_talos

PHASES = [("ds", 300), ("right", 400), ("ds", 100), ("left", 400), ("ds", 301)]


def walking_log(scenario, controller, zmp_offset, torque_scale=1.0):
    count = sum(samples for _, samples in PHASES)
    log = synthetic_run_log((count - 1) * 0.001, scenario=scenario, controller=controller)
    left, right = walking_contacts(count, PHASES)
    log.channels["left_contact_reference"], log.channels["right_contact_reference"] = left, right
    log.channels["zmp"] = log["zmp_reference"] + [zmp_offset, zmp_offset / 2, 0.0]
    com = log["com"].copy()
    com[:, 0] = np.linspace(0.0, 0.4, count)
    log.channels["com"] = com
    torques = np.full((count, 32), 5.0 * torque_scale)
    velocity = np.zeros((count, 38))
    velocity[:, 6:] = 0.2
    log.channels["applied_torques"], log.channels["v"] = torques, velocity
    return log


@pytest.fixture(scope="module")
def campaign_logs():
    load_talos()
    offsets = {"ik": 0.03, "tsid-position": 0.02, "tsid-torque": 0.01}
    scales = {"ik": 3.0, "tsid-position": 2.0, "tsid-torque": 1.0}
    return {
        (spec.scenario, spec.controller): walking_log(
            spec.scenario, spec.controller, offsets[spec.controller], scales[spec.controller]
        )
        for spec in PAPER_CAMPAIGN
    }


def test_cells_read_ours_then_paper():
    assert cell(0.0214, 0.019) == "0.021 (0.019)"
    assert cell(None, 0.019) == "- (0.019)"
    assert cell(1.5, None, 2) == "1.50 (-)"


def test_report_has_every_table_in_the_papers_layout_and_every_figure(tmp_path, campaign_logs):
    summaries = {pair: summarize(log) for pair, log in campaign_logs.items()}
    path = write_report(summaries, lambda s, c: campaign_logs.get((s, c)), tmp_path)
    text = path.read_text()
    for title in TABLE_TITLES:
        assert f"### {title}:" in text
    # Table II, IK row x-axis: our 0.030 offset beside the paper's 0.019.
    assert "| IK | x-axis | 0.030 (0.019) | 0.000 (0.022) | 0.030 (0.131) |" in text
    assert "|  | y-axis | 0.005 (0.011) |" in text  # Table II, TSID torque (paper 0.011)
    assert "### Main table: every run of the paper, ours (paper)" in text
    assert "| TSID torque | 60cm | completed | 0.010 (-) | 0.005 (-) |" in text
    # Table VI, TSID torque at 60 cm, E_m = 32 joints * 5 N m * 0.2 rad/s * 1.5 s = 48.0 J.
    assert "| TSID torque | 60cm | 48.0 (3147.2) |" in text
    for name in ("fig4_zmp_walk20", "fig5_left_force_walk20", "fig6_walk60", "fig7_angular_momentum_walk60",
                 "fig8_zmp_platforms", "fig9_zmp_stairs"):
        figure = tmp_path / "figures" / f"{name}.png"
        assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"figures/{name}.png" in text


def test_findings_follow_the_numbers(campaign_logs):
    summaries = {pair: summarize(log) for pair, log in campaign_logs.items()}
    verdicts = {item.claim: item.reproduced for item in findings(summaries)}
    assert verdicts["TSID torque tracks the planned ZMP best on platforms (Table IV)"] is True
    assert verdicts["TSID torque costs least (stairs, Table VI)"] is True
    assert verdicts["TSID position consumes less energy than IK (Table VI)"] is True
    assert verdicts["TSID torque walks 60 cm steps at 0.6 m/s (Section VI-B)"] is True
    # Uniform torques: every ankle carries 2/32 of the squared torque, the same in every phase -> no stance ordering.
    assert verdicts["Position schemes: the stance ankle is the most passive phase, opposite to the human (Table VII)"] is False
    # Equal compute times everywhere: a tie is no win for IK.
    assert verdicts["IK has the fastest control loop (walk20, Table VIII)"] is False
    # Now make IK the best ZMP tracker on stairs and drop the 60 cm run.
    summaries[("stairs", "ik")] = summarize(walking_log("stairs", "ik", 0.001))
    del summaries[("walk60", "tsid-torque")]
    verdicts = {item.claim: item.reproduced for item in findings(summaries)}
    assert verdicts["TSID torque tracks the planned ZMP best on stairs (Table V)"] is False
    assert verdicts["TSID torque walks 60 cm steps at 0.6 m/s (Section VI-B)"] is None
    walks = "The three controllers walk every scenario, including the faster 20 cm walk (Section VI)"
    assert verdicts[walks] is True
    del summaries[("platforms", "ik")]
    assert {item.claim: item.reproduced for item in findings(summaries)}[walks] is None


def test_a_fallen_run_is_marked_in_the_tables(tmp_path, campaign_logs):
    logs = dict(campaign_logs)
    fallen = walking_log("stairs", "ik", 0.03)
    fallen.metadata.update(status="fell", event_time=1.2)
    logs[("stairs", "ik")] = fallen
    summaries = {pair: summarize(log) for pair, log in logs.items()}
    text = write_report(summaries, lambda s, c: logs.get((s, c)), tmp_path).read_text()
    assert "| IK † | x-axis |" in text
    assert "| stairs | IK | fell at t = 1.20 s |" in text
    del summaries[("platforms", "ik")]  # a missing run does not hide a known failure
    verdicts = {item.claim: item.reproduced for item in findings(summaries)}
    assert verdicts["The three controllers walk every scenario, including the faster 20 cm walk (Section VI)"] is False
    # A run cut short is not compared with full ones.
    assert verdicts["TSID torque tracks the planned ZMP best on stairs (Table V)"] is None
