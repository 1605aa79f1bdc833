"""The actuator work per joint group and phase, and the swing ankle's spectrum, on closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from pipelines.evaluation.metrics import mechanical_work
from pipelines.evaluation.metrics.energy_breakdown import energy_breakdown, swing_ankle_spectrum
from robot import load_talos

# 0.5 s standing, 0.3 s double support (after the first lift-off), 1.2 s on the left foot (the right swings),
# 0.3 s double support, 0.2 s on the right foot, 0.5 s standing after the last touch-down
PHASES = [("ds", 500), ("right", 300), ("ds", 300), ("left", 1200), ("ds", 300), ("right", 200), ("ds", 501)]


@pytest.fixture(scope="module")
def names():
    return list(load_talos().actuated_joint_names)


def _walk(synthetic_run_log, walking_contacts):
    count = sum(samples for _, samples in PHASES)
    log = synthetic_run_log((count - 1) * 0.001)
    left, right = walking_contacts(count, PHASES)
    log.channels["left_contact_reference"], log.channels["right_contact_reference"] = left, right
    return log, left, right


def test_each_joints_work_lands_in_its_group_phase_and_role(synthetic_run_log, walking_contacts, names):
    log, left, right = _walk(synthetic_run_log, walking_contacts)
    knee, ankle = names.index("leg_right_4_joint"), names.index("leg_right_5_joint")
    torques, velocity = np.zeros((len(log.time), 32)), np.zeros((len(log.time), 38))
    torques[:, knee], velocity[:, 6 + knee] = 20.0, 0.5  # +10 W on the right knee throughout
    torques[:, ankle], velocity[:, 6 + ankle] = -4.0, 0.5  # -2 W: the right ankle brakes throughout
    log.channels["applied_torques"], log.channels["v"] = torques, velocity
    shares = energy_breakdown(log, names)
    # The right leg swings during the left stance (1.2 s) and stands in the right stances (0.3 + 0.2 s); the
    # gait window runs from the first lift-off to the last touch-down, with 0.6 s of double support inside.
    assert shares[("single_support", "swing_knee")].positive == pytest.approx(10.0 * 1.2, rel=1e-9)
    assert shares[("single_support", "stance_knee")].positive == pytest.approx(10.0 * 0.5, rel=1e-9)
    assert shares[("double_support", "stance_knee")].positive == pytest.approx(10.0 * 0.6, rel=1e-9)
    assert shares[("standing", "stance_knee")].positive == pytest.approx(10.0 * 1.0, abs=0.011)
    assert shares[("single_support", "swing_ankle")].braking == pytest.approx(2.0 * 1.2, rel=1e-9)
    assert shares[("single_support", "swing_ankle")].positive == 0.0
    # Every joule is counted once: the parts add up to E_m (Eq. 10).
    total = sum(share.positive + share.braking for share in shares.values())
    assert total == pytest.approx(mechanical_work(log, mass=90.0).mechanical_work, rel=1e-12)


def test_the_swing_ankles_spectrum_peaks_at_its_oscillation_with_parsevals_power(synthetic_run_log, walking_contacts,
                                                                                   names):
    log, left, right = _walk(synthetic_run_log, walking_contacts)
    ankle = names.index("leg_right_5_joint")
    torques = np.zeros((len(log.time), 32))
    amplitude, frequency = 3.0, 40.0  # N m, Hz
    torques[:, ankle] = amplitude * np.sin(2 * np.pi * frequency * log.time)
    log.channels["applied_torques"] = torques
    frequencies, torque, rate = swing_ankle_spectrum(log, names)
    assert frequencies[np.argmax(torque)] == pytest.approx(frequency, abs=1.0)
    # the PSD integrates to the signal's mean square, A^2 / 2 (the left ankle's flights carry no torque:
    # the right's 1.2 s and the left's 0.5 s are averaged by length)
    power = np.sum(torque) * (frequencies[1] - frequencies[0])
    assert power == pytest.approx(amplitude**2 / 2 * 1.2 / (1.2 + 0.3 + 0.2), rel=0.05)
    assert np.all(rate == 0.0)


def test_the_command_prints_the_table_and_the_bands_and_fails_on_a_missing_log(synthetic_run_log, walking_contacts,
                                                                              tmp_path, capsys):
    from pipelines.evaluation.metrics.energy_breakdown import main

    log, _, _ = _walk(synthetic_run_log, walking_contacts)
    log.save(tmp_path / "walk.npz")
    assert main([str(tmp_path / "walk.npz")]) == 0
    out = capsys.readouterr().out
    assert "| swing_ankle | 0.0 / 0.0 |" in out and "150-500 Hz" in out
    assert main([str(tmp_path / "missing.npz")]) == 1
