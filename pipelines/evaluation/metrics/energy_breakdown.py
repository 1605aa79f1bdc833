"""Where a run's actuator work goes: per joint group and gait phase, its positive and braking parts.

With ``p_i = tau_i omega_i`` (W) the power of joint i (the applied torque on the joint rate, as in
``mechanical_work``), a group G of joints and a set of samples S (each of duration ``dt``),

    E+(G, S) = sum_S sum_G max(p_i, 0) dt,     E-(G, S) = sum_S sum_G max(-p_i, 0) dt      (J)

so that E_m = sum over groups and phases of E+ + E-. The phases are ``passivity_gait_measure``'s, cut
from the reference contact flags inside the gait window, plus the standing before and after it:
``standing``, ``double_support`` and ``single_support``. In single support each leg's joints are split
by the leg's role, ``stance`` or ``swing``; in the other phases a leg is ``stance``. The groups: per
role, the hip (yaw, roll, pitch: ``leg_*_1..3``), the knee (``leg_*_4``), the ankle (pitch, roll:
``leg_*_5..6``); then the torso, and the arms with the head and grippers (``upper``).

The swing ankle's spectrum (``swing_ankle_spectrum``): the one-sided power spectral density of the
swing ankle's pitch torque and rate over the flying samples, by Welch's method (``scipy.signal.welch``,
1 s Hann segments) on each flying stretch, averaged with their lengths as weights.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipelines.evaluation.metrics.passivity_gait_measure import gait_window
from pipelines.evaluation.metrics.run_signals import MetricError, applied_torques, channel, joint_velocities, sample_durations
from robot import FOOT_NAMES
from sim.run_log import RunLog

LEG_GROUPS = {"hip": (1, 2, 3), "knee": (4,), "ankle": (5, 6)}  # leg_{foot}_N_joint
PHASES = ("standing", "double_support", "single_support")
ROLES = ("stance", "swing")


@dataclass(frozen=True)
class EnergyShare:
    positive: float  # J, E+
    braking: float  # J, E-


def _joint_index(names: list[str]) -> dict[str, int]:
    return {name: index for index, name in enumerate(names)}


def _joint_names() -> list[str]:
    from robot import load_talos

    return list(load_talos().actuated_joint_names)


def energy_breakdown(log: RunLog, joint_names: list[str] | None = None) -> dict[tuple[str, str], EnergyShare]:
    """``{(phase, group): EnergyShare}``; group names ``stance_hip``, ``swing_ankle``, ``torso``, ``upper``..."""
    names = joint_names or _joint_names()
    index = _joint_index(names)
    power = applied_torques(log) * joint_velocities(log)
    durations = sample_durations(log)
    contacts = {foot: np.asarray(channel(log, f"{foot}_contact_reference"), dtype=bool) for foot in FOOT_NAMES}
    window = gait_window(contacts)
    both = contacts["left"] & contacts["right"]
    phase_of = {
        "standing": ~window,
        "double_support": window & both,
        "single_support": window & ~both,
    }
    legs = {foot: {group: [index[f"leg_{foot}_{n}_joint"] for n in numbers] for group, numbers in LEG_GROUPS.items()}
            for foot in FOOT_NAMES}
    leg_joints = {i for foot in legs.values() for group in foot.values() for i in group}
    torso = [i for name, i in index.items() if name.startswith("torso_")]
    upper = [i for i in range(len(names)) if i not in leg_joints and i not in torso]
    shares: dict[tuple[str, str], EnergyShare] = {}

    def add(phase: str, group: str, mask: np.ndarray, joints: list[int]) -> None:
        block = power[np.ix_(mask, joints)] * durations[mask, None]
        previous = shares.get((phase, group), EnergyShare(0.0, 0.0))
        shares[(phase, group)] = EnergyShare(previous.positive + float(np.clip(block, 0.0, None).sum()),
                                             previous.braking + float(np.clip(-block, 0.0, None).sum()))

    for phase, mask in phase_of.items():
        for foot in FOOT_NAMES:
            swinging = mask & ~contacts[foot] if phase == "single_support" else np.zeros_like(mask)
            for role, samples in (("stance", mask & ~swinging), ("swing", swinging)):
                for group, joints in legs[foot].items():
                    add(phase, f"{role}_{group}", samples, joints)
        add(phase, "torso", mask, torso)
        add(phase, "upper", mask, upper)
    return shares


def swing_ankle_spectrum(log: RunLog, joint_names: list[str] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(frequencies Hz, torque PSD (N m)^2/Hz, rate PSD (rad/s)^2/Hz) of the swing ankle's pitch."""
    from scipy.signal import welch

    names = joint_names or _joint_names()
    index = _joint_index(names)
    torques, rates = applied_torques(log), joint_velocities(log)
    period = float(np.median(sample_durations(log)))
    segment = int(round(1.0 / period))
    contacts = {foot: np.asarray(channel(log, f"{foot}_contact_reference"), dtype=bool) for foot in FOOT_NAMES}
    window = gait_window(contacts)
    weighted: list[tuple[int, np.ndarray, np.ndarray]] = []
    for foot in FOOT_NAMES:
        flying = np.flatnonzero(window & ~contacts[foot])
        if flying.size == 0:
            continue
        stretches = np.split(flying, np.flatnonzero(np.diff(flying) > 1) + 1)
        joint = index[f"leg_{foot}_5_joint"]
        for stretch in stretches:
            if stretch.size < 64:
                continue
            size = min(segment, stretch.size)
            frequencies, torque = welch(torques[stretch, joint], fs=1.0 / period, nperseg=size, nfft=segment)
            _, rate = welch(rates[stretch, joint], fs=1.0 / period, nperseg=size, nfft=segment)
            weighted.append((stretch.size, torque, rate))
    if not weighted:
        raise MetricError(log, "no flying stretch of 64 samples or more for the swing ankle's spectrum")
    total = sum(size for size, _, _ in weighted)
    torque_psd = sum(size * torque for size, torque, _ in weighted) / total
    rate_psd = sum(size * rate for size, _, rate in weighted) / total
    return frequencies, torque_psd, rate_psd


BANDS = ((0.0, 5.0), (5.0, 20.0), (20.0, 50.0), (50.0, 150.0), (150.0, 500.0))  # Hz, the spectrum's summary


def main(argv: list[str] | None = None) -> int:
    """``python -m pipelines.evaluation.metrics.energy_breakdown LOG.npz...``: per log, the E+ / E- table
    (J) and the swing ankle pitch torque's mean square per frequency band ((N m)^2)."""
    import argparse
    from pathlib import Path

    from sim.run_log import RunLogError, load_run_log

    parser = argparse.ArgumentParser(prog="python -m pipelines.evaluation.metrics.energy_breakdown")
    parser.add_argument("logs", nargs="+", type=Path, help="run logs (.npz)")
    names, failed = _joint_names(), 0
    for path in parser.parse_args(argv).logs:
        try:
            log = load_run_log(path)
            shares = energy_breakdown(log, names)
            frequencies, torque, _ = swing_ankle_spectrum(log, names)
        except (OSError, RunLogError, MetricError) as error:
            print(f"{path}: {error}")
            failed += 1
            continue
        print(f"{path}: E+ / E- (J)")
        print(f"| group | {' | '.join(PHASES)} |\n|---|{'---|' * len(PHASES)}")
        for group in sorted({group for _, group in shares}):
            cells = [f"{shares[(p, group)].positive:.1f} / {shares[(p, group)].braking:.1f}" if (p, group) in shares
                     else "-" for p in PHASES]
            print(f"| {group} | {' | '.join(cells)} |")
        step = frequencies[1] - frequencies[0]
        bands = [f"{low:g}-{high:g} Hz {np.sum(torque[(frequencies >= low) & (frequencies < high)]) * step:.3f}"
                 for low, high in BANDS]
        print("swing ankle pitch torque, mean square per band (N m)^2: " + ", ".join(bands))
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
