"""The evaluation report: the paper's Tables II-VIII from our runs, Figures 4-9, and its findings checked.

Each table cell reads ``ours (paper)``: our number first, the paper's in
parentheses (``-`` where a side has none). Units follow the paper: metres for
tracking errors, J and J/kg/m for Eq. 10, milliseconds for compute times. A
controller label marked ``†`` ran on a run that did not complete (fell or
stopped): its statistics cover the run until it ended.

Figures (PNG, matplotlib's Agg backend), named after the paper's:

- ``fig4_zmp_walk20.png``, ``fig8_zmp_platforms.png``, ``fig9_zmp_stairs.png``:
  measured ZMP x and y of the three controllers against the planned ZMP;
- ``fig5_left_force_walk20.png``: vertical contact force on the left sole;
- ``fig6_walk60.png``: feet, CoM, DCM and ZMP of the 60 cm walk (TSID torque),
  measured (solid) and planned (dashed), x and y;
- ``fig7_angular_momentum_walk60.png``: centroidal angular momentum, 3 axes.

Findings are the paper's qualitative claims (Section VI, conclusion), each
decided by a stated test on our numbers: reproduced, not reproduced, or
undecided when a run it needs is missing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pipelines import paper_results as paper  # noqa: E402
from pipelines.metrics.run_summary import RunSummary  # noqa: E402
from sim.run_log import RunLog  # noqa: E402

Summaries = dict[tuple[str, str], RunSummary]
LogLoader = Callable[[str, str], "RunLog | None"]
DASH = "-"
CONTROLLER_COLOURS = {"ik": "tab:blue", "tsid-position": "tab:orange", "tsid-torque": "tab:green"}
TABLE_SCENARIOS = ("walk20", "platforms", "stairs")  # the columns of Tables VI-VIII (plus walk60 for torque)


@dataclass(frozen=True)
class Finding:
    """One qualitative claim of the paper and whether our numbers reproduce it."""

    claim: str
    test: str  # how our numbers decide it
    evidence: str  # our numbers
    reproduced: bool | None  # None: a run it needs is missing

    @property
    def verdict(self) -> str:
        return {True: "reproduced", False: "NOT reproduced", None: "undecided (runs missing or cut short)"}[
            self.reproduced
        ]


def number(value: float | None, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return DASH
    return f"{value:.{digits}f}"


def cell(ours: float | None, theirs: float | None, digits: int = 3) -> str:
    """``ours (paper)``."""
    return f"{number(ours, digits)} ({number(theirs, digits)})"


def _label(summaries: Summaries, scenario: str, controller: str) -> str:
    label = paper.CONTROLLER_LABELS.get(controller, controller)
    summary = summaries.get((scenario, controller))
    if summary is None:
        return f"{label} (no run)"
    return label + (" †" if summary.fall.ended_early else "")


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines


def _error_rows(error, paper_axes, label: str) -> list[list[str]]:
    rows = []
    for index, axis in enumerate(paper.AXES):
        ours = None if error is None else error[axis]
        theirs = None if paper_axes is None else paper_axes[axis]
        rows.append(
            [
                label if index == 0 else "",
                f"{axis}-axis",
                cell(ours and ours.average, theirs and theirs.average),
                cell(ours and ours.standard_deviation, theirs and theirs.standard_deviation),
                cell(ours and ours.peak, theirs and theirs.peak),
            ]
        )
    return rows


ERROR_HEADER = ["Control scheme", "Axis", "Average [m]", "Standard deviation [m]", "Peaks [m]"]


def zmp_table(summaries: Summaries, scenario: str) -> list[str]:
    """Tables II, IV, V: ZMP error against the planned ZMP."""
    number_ = paper.ZMP_TABLE_NUMBERS.get(scenario)
    title = f"TABLE {number_}" if number_ else "Supplementary table"
    lines = [f"### {title}: ZMP error of the {paper.SCENARIO_LABELS[scenario]} simulation", ""]
    rows = []
    for controller in paper.CONTROLLERS:
        summary = summaries.get((scenario, controller))
        paper_axes = paper.ZMP_ERROR.get(scenario, {}).get(controller)
        rows += _error_rows(summary and summary.zmp_error, paper_axes, _label(summaries, scenario, controller))
    return lines + _table(ERROR_HEADER, rows)


def zmp_desired_table(summaries: Summaries) -> list[str]:
    """Supplementary: position schemes' ZMP against their own desired ZMP z* (Eq. 3)."""
    lines = [
        "### Supplementary: ZMP error of the position schemes against their desired ZMP z* (Eq. 3)",
        "",
        "The paper compares the torque scheme's ZMP to the planned one and describes the position schemes as",
        "tracking the ZMP reference of Eq. 3; the paper's numbers are repeated for comparison.",
        "",
    ]
    rows = []
    for scenario in ("walk20", "platforms", "stairs"):
        for controller in ("ik", "tsid-position"):
            summary = summaries.get((scenario, controller))
            label = f"{_label(summaries, scenario, controller)}, {paper.SCENARIO_LABELS[scenario]}"
            rows += _error_rows(summary and summary.zmp_error_desired, paper.ZMP_ERROR[scenario][controller], label)
    return lines + _table(ERROR_HEADER, rows)


def walk60_tracking_table(summaries: Summaries) -> list[str]:
    """Table III: CoM and feet tracking errors of the 60 cm walk (TSID torque)."""
    summary = summaries.get(("walk60", "tsid-torque"))
    marker = "" if summary is None or not summary.fall.ended_early else " †"
    lines = [f"### TABLE III: CoM and feet error of the 60 cm step walk (TSID torque{marker})", ""]
    rows = []
    for body, paper_axes in paper.WALK60_TRACKING_ERROR.items():
        error = None if summary is None else summary.tracking.get(body)
        rows += _error_rows(error, paper_axes, paper.TRACKING_BODY_LABELS[body])
    return lines + _table(["Body", "Axis", "Average [m]", "Standard deviation [m]", "Peaks [m]"], rows)


def _scenarios_of(controller: str) -> tuple[str, ...]:
    return ("walk20", "walk60", "platforms", "stairs") if controller == "tsid-torque" else TABLE_SCENARIOS


def energy_table(summaries: Summaries) -> list[str]:
    """Table VI: mechanical work and costs of transport."""
    lines = [
        "### TABLE VI: Results of the specific cost of transport",
        "",
        "m = the URDF mass (90.27 kg); the paper's numbers imply m = 100 kg (E_m / C_et = m g D with D = 1.2 m).",
        "",
    ]
    rows = []
    for name, row in paper.ENERGY_COST_REFERENCE_ROWS.items():
        rows.append(
            [name, DASH, cell(None, row.mechanical_work, 1), cell(None, row.positive_mechanical_work, 1),
             cell(None, row.energetic_cost_of_transport, 2), cell(None, row.mechanical_cost_of_transport, 2)]
        )
    for controller in paper.CONTROLLERS:
        for scenario in _scenarios_of(controller):
            summary = summaries.get((scenario, controller))
            work = None if summary is None else summary.work
            theirs = paper.ENERGY_COST[controller][scenario]
            rows.append(
                [
                    _label(summaries, scenario, controller),
                    paper.SCENARIO_LABELS[scenario],
                    cell(work and work.mechanical_work, theirs.mechanical_work, 1),
                    cell(work and work.positive_mechanical_work, theirs.positive_mechanical_work, 1),
                    cell(work and work.energetic_cost_of_transport, theirs.energetic_cost_of_transport, 2),
                    cell(work and work.mechanical_cost_of_transport, theirs.mechanical_cost_of_transport, 2),
                ]
            )
    header = ["Control scheme", "Simulation", "E_m [J]", "E_m+ [J]", "C_et [J/kg/m]", "C_mt [J/kg/m]"]
    return lines + _table(header, rows)


def passivity_table(summaries: Summaries) -> list[str]:
    """Table VII: PGM on three gait stages."""
    human = paper.PASSIVITY_GAIT_MEASURE_HUMAN
    lines = ["### TABLE VII: Results of the PGM on three gait stages", ""]
    rows = [["Human", "50cm", cell(None, human.double_support, 2), cell(None, human.single_support, 2),
             cell(None, human.flying_foot, 2)]]
    for controller in paper.CONTROLLERS:
        for scenario in _scenarios_of(controller):
            summary = summaries.get((scenario, controller))
            pgm = None if summary is None else summary.passivity
            theirs = paper.PASSIVITY_GAIT_MEASURE[controller][scenario]
            rows.append(
                [
                    _label(summaries, scenario, controller),
                    paper.SCENARIO_LABELS[scenario],
                    cell(pgm and pgm.double_support.value, theirs.double_support, 2),
                    cell(pgm and pgm.single_support.value, theirs.single_support, 2),
                    cell(pgm and pgm.flying_foot.value, theirs.flying_foot, 2),
                ]
            )
    return lines + _table(["Control scheme", "Simulation", "Double S.", "Single S.", "Flying F."], rows)


def compute_time_table(summaries: Summaries) -> list[str]:
    """Table VIII: per-step compute time (ms)."""
    lines = [
        "### TABLE VIII: Comparison of the execution time [ms]",
        "",
        "TSID torque's first column is the 20 cm walk, the 60 cm walk in brackets [ ]. The peak is one step's",
        "worst wall time, so it also measures the machine's load; our 99th percentile (no paper value) is the",
        "steadier figure.",
        "",
    ]
    rows = []
    names = {"average": "Average", "peak": "Peaks", "percentile_99": "99th percentile"}
    for controller in paper.CONTROLLERS:
        for statistic, name in names.items():
            row = [_label(summaries, "walk20", controller) if statistic == "average" else "", name]
            for scenario in TABLE_SCENARIOS:
                text = _time_cell(summaries, controller, scenario, statistic)
                if scenario == "walk20" and controller == "tsid-torque":
                    text += f" [{_time_cell(summaries, controller, 'walk60', statistic)}]"
                row.append(text)
            rows.append(row)
    return lines + _table(["Control scheme", "Statistic", "20cm [60cm]", "Platforms", "Stairs"], rows)


def _time_cell(summaries: Summaries, controller: str, scenario: str, statistic: str) -> str:
    summary = summaries.get((scenario, controller))
    ours = None if summary is None or summary.compute is None else getattr(summary.compute, statistic)
    theirs = paper.COMPUTE_TIME_MS[controller].get(scenario)
    return cell(ours, getattr(theirs, statistic, None), 2)


def main_table(summaries: Summaries) -> list[str]:
    """One line per run of the campaign: outcome, ZMP error, C_et, PGM, compute time, each ours (paper)."""
    lines = ["### Main table: every run of the paper, ours (paper)", ""]
    rows = []
    for controller in paper.CONTROLLERS:
        scenarios = _scenarios_of(controller)
        scenarios = scenarios[:1] + ("walk20_fast",) + scenarios[1:]  # the faster walk: no paper numbers
        for scenario in scenarios:
            summary = summaries.get((scenario, controller))
            zmp = paper.ZMP_ERROR.get(scenario, {}).get(controller)
            energy = paper.ENERGY_COST[controller].get(scenario)
            pgm = paper.PASSIVITY_GAIT_MEASURE[controller].get(scenario)
            time = paper.COMPUTE_TIME_MS[controller].get(scenario)
            ours_zmp = None if summary is None else summary.zmp_error
            ours_work = None if summary is None else summary.work
            ours_pgm = None if summary is None else summary.passivity
            ours_time = None if summary is None else summary.compute
            if summary is None:
                outcome = "no run"
            elif summary.fall.ended_early:
                outcome = f"{summary.fall.status}" + (f" at {summary.fall.time:.1f} s" if summary.fall.time else "")
            else:
                outcome = "completed"
            rows.append(
                [
                    paper.CONTROLLER_LABELS[controller],
                    paper.SCENARIO_LABELS[scenario],
                    outcome,
                    cell(ours_zmp and ours_zmp["x"].average, zmp and zmp["x"].average),
                    cell(ours_zmp and ours_zmp["y"].average, zmp and zmp["y"].average),
                    cell(ours_work and ours_work.energetic_cost_of_transport,
                         getattr(energy, "energetic_cost_of_transport", None), 2),
                    " / ".join(
                        cell(ours_pgm and getattr(ours_pgm, phase).value, getattr(pgm, phase, None), 2)
                        for phase in ("double_support", "single_support", "flying_foot")
                    ),
                    cell(ours_time and ours_time.average, getattr(time, "average", None), 2),
                ]
            )
    header = ["Controller", "Simulation", "Outcome", "ZMP x avg [m]", "ZMP y avg [m]", "C_et [J/kg/m]",
              "PGM DS / SS / FF", "Step time avg [ms]"]
    return lines + _table(header, rows)


def runs_table(summaries: Summaries) -> list[str]:
    """Every run: outcome, simulated time, wall time."""
    lines = ["### Runs", ""]
    rows = []
    for (scenario, controller), summary in sorted(summaries.items()):
        fall = summary.fall
        outcome = fall.status + (" (fell)" if fall.fell and fall.status != "fell" else "")
        if fall.time is not None:
            outcome += f" at t = {fall.time:.2f} s"
        rows.append(
            [
                scenario,
                paper.CONTROLLER_LABELS.get(controller, controller),
                outcome,
                number(fall.simulated_time, 2),
                number(summary.wall_time, 0),
                number(summary.real_time_factor, 2),
                number(summary.peak_left_vertical_force, 0),
            ]
        )
    header = ["Scenario", "Controller", "Outcome", "Simulated [s]", "Wall [s]", "Real-time factor", "Peak left f_z [N]"]
    return lines + _table(header, rows)


# ---------------------------------------------------------------- findings


def _mean_zmp_error(summary: RunSummary | None) -> float | None:
    if summary is None or summary.zmp_error is None:
        return None
    return 0.5 * (summary.zmp_error["x"].average + summary.zmp_error["y"].average)


def _values(summaries: Summaries, scenario: str, controllers, get) -> dict[str, float] | None:
    """Each controller's number, or None when a run is missing or ended early.

    Statistics of a run cut short (a fall, a controller error) cover another
    stretch of the motion than the others': comparing them would decide nothing.
    """
    values = {}
    for controller in controllers:
        summary = summaries.get((scenario, controller))
        value = None if summary is None or summary.fall.ended_early else get(summary)
        if value is None:
            return None
        values[controller] = value
    return values


def _format(values: dict[str, float], digits: int = 3) -> str:
    return ", ".join(f"{paper.CONTROLLER_LABELS[c]} {v:.{digits}f}" for c, v in values.items())


def _strictly_lowest(values: dict[str, float], controller: str) -> bool:
    """``controller``'s value is below every other controller's (a tie is not a win)."""
    return all(values[controller] < value for other, value in values.items() if other != controller)


def _best_is_torque(summaries: Summaries, scenario: str, get, what: str, claim: str, digits: int = 3) -> Finding:
    values = _values(summaries, scenario, paper.CONTROLLERS, get)
    test = f"TSID torque has the lowest {what} on {paper.SCENARIO_LABELS[scenario]}"
    if values is None:
        return Finding(claim, test, DASH, None)
    return Finding(claim, test, _format(values, digits), _strictly_lowest(values, "tsid-torque"))


def _completed(summary: RunSummary | None) -> bool | None:
    return None if summary is None else not summary.fall.ended_early


def findings(summaries: Summaries) -> list[Finding]:
    """The paper's qualitative claims, each decided on our numbers."""
    result = []
    for scenario in ("platforms", "stairs"):
        result.append(
            _best_is_torque(
                summaries, scenario, _mean_zmp_error, "mean ZMP error (average of the x and y averages, m)",
                f"TSID torque tracks the planned ZMP best on {scenario} (Table {paper.ZMP_TABLE_NUMBERS[scenario]})",
            )
        )

    def cost(summary: RunSummary):
        return None if summary.work is None else summary.work.energetic_cost_of_transport

    for scenario in TABLE_SCENARIOS:
        result.append(
            _best_is_torque(summaries, scenario, cost, "C_et", f"TSID torque costs least ({scenario}, Table VI)", 2)
        )
    position_pairs = [
        _values(summaries, scenario, ("ik", "tsid-position"), cost) for scenario in TABLE_SCENARIOS
    ]
    test = "C_et of TSID position below IK's on the 20 cm walk, platforms and stairs"
    if any(pair is None for pair in position_pairs):
        result.append(Finding("TSID position consumes less energy than IK (Table VI)", test, DASH, None))
    else:
        evidence = "; ".join(f"{s}: {_format(p, 2)}" for s, p in zip(TABLE_SCENARIOS, position_pairs))
        verdict = all(p["tsid-position"] < p["ik"] for p in position_pairs)
        result.append(Finding("TSID position consumes less energy than IK (Table VI)", test, evidence, verdict))

    result.append(_position_ankle_finding(summaries))
    result.append(_torque_ankle_finding(summaries))

    def average_time(summary: RunSummary):
        return None if summary.compute is None else summary.compute.average

    for scenario in TABLE_SCENARIOS:
        values = _values(summaries, scenario, paper.CONTROLLERS, average_time)
        test = f"IK has the lowest average compute time per step on {paper.SCENARIO_LABELS[scenario]}"
        claim = f"IK has the fastest control loop ({scenario}, Table VIII)"
        if values is None:
            result.append(Finding(claim, test, DASH, None))
        else:
            result.append(Finding(claim, test, _format(values, 2) + " ms", _strictly_lowest(values, "ik")))

    walk60 = summaries.get(("walk60", "tsid-torque"))
    evidence = DASH if walk60 is None else f"{walk60.fall.status}, {walk60.fall.simulated_time:.1f} s simulated"
    result.append(
        Finding("TSID torque walks 60 cm steps at 0.6 m/s (Section VI-B)", "walk60 with TSID torque completes without a fall",
                evidence, _completed(walk60))
    )
    expected = [(s, c) for s in paper.SCENARIO_LABELS if s != "walk60" for c in paper.CONTROLLERS]
    states = {pair: _completed(summaries.get(pair)) for pair in expected}
    failed = [f"{s}/{c}" for (s, c), ok in states.items() if ok is False]
    missing = [f"{s}/{c}" for (s, c), ok in states.items() if ok is None]
    # One run that did not complete decides it; only without one do missing runs leave it open.
    verdict = False if failed else (None if missing else True)
    result.append(
        Finding("The three controllers walk every scenario, including the faster 20 cm walk (Section VI)",
                "every run of the three controllers on walk20, walk20_fast, platforms, stairs completes",
                "did not complete: " + (", ".join(failed) if failed else "none")
                + (f"; missing: {', '.join(missing)}" if missing else ""), verdict)
    )

    def peak_force(summary: RunSummary):
        return summary.peak_left_vertical_force

    values = _values(summaries, "walk20", paper.CONTROLLERS, peak_force)
    test = "TSID torque's peak left-foot vertical force on the 20 cm walk is below both position schemes'"
    claim = "Torque control lands the feet without the impact peaks of position control (Fig. 5)"
    if values is None:
        result.append(Finding(claim, test, DASH, None))
    else:
        verdict = values["tsid-torque"] < min(values["ik"], values["tsid-position"])
        result.append(Finding(claim, test, _format(values, 0) + " N", verdict))

    def tracking(summary: RunSummary):
        errors = [summary.tracking.get(body) for body in ("com", "left_foot", "right_foot")]
        if any(e is None for e in errors):
            return None
        return max(max(e["x"].average, e["y"].average) for e in errors)

    values = _values(summaries, "walk20", paper.CONTROLLERS, tracking)
    claim = "CoM and feet are tracked within 1 cm on the 20 cm walk by all three controllers (Section VI-A)"
    test = "largest average x/y error of CoM and soles below 0.01 m for each controller"
    if values is None:
        result.append(Finding(claim, test, DASH, None))
    else:
        result.append(Finding(claim, test, _format(values, 4) + " m", all(v < 0.01 for v in values.values())))
    return result


def _position_ankle_finding(summaries: Summaries) -> Finding:
    claim = "Position schemes: the stance ankle is the most passive phase, opposite to the human (Table VII)"
    test = "for IK and TSID position on each scenario, PGM single support > double support and > flying foot"
    evidence, verdict = [], True
    for controller in ("ik", "tsid-position"):
        for scenario in TABLE_SCENARIOS:
            summary = summaries.get((scenario, controller))
            pgm = None if summary is None or summary.fall.ended_early else summary.passivity
            if pgm is None or None in (pgm.double_support.value, pgm.single_support.value, pgm.flying_foot.value):
                return Finding(claim, test, DASH, None)
            ss, ds, ff = pgm.single_support.value, pgm.double_support.value, pgm.flying_foot.value
            evidence.append(f"{paper.CONTROLLER_LABELS[controller]} {scenario} DS/SS/FF {ds:.2f}/{ss:.2f}/{ff:.2f}")
            verdict &= ss > ds and ss > ff
    return Finding(claim, test, "; ".join(evidence), verdict)


def _torque_ankle_finding(summaries: Summaries) -> Finding:
    claim = "TSID torque: flying ankle passive, double support almost passive (PGM ~ 0.9) (Table VII)"
    test = "TSID torque PGM flying foot >= 0.9 and double support >= 0.85 on every scenario"
    evidence, verdict = [], True
    for scenario in _scenarios_of("tsid-torque"):
        summary = summaries.get((scenario, "tsid-torque"))
        pgm = None if summary is None or summary.fall.ended_early else summary.passivity
        if pgm is None or None in (pgm.double_support.value, pgm.flying_foot.value):
            return Finding(claim, test, DASH, None)
        evidence.append(f"{scenario} DS/FF {pgm.double_support.value:.2f}/{pgm.flying_foot.value:.2f}")
        verdict &= pgm.flying_foot.value >= 0.9 and pgm.double_support.value >= 0.85
    return Finding(claim, test, "; ".join(evidence), verdict)


def findings_section(items: list[Finding]) -> list[str]:
    lines = ["## The paper's findings on our numbers", ""]
    for item in items:
        lines.append(f"- **{item.verdict}**: {item.claim}. Test: {item.test}. Ours: {item.evidence}.")
    return lines


# ---------------------------------------------------------------- figures


def _time_of(log: RunLog) -> np.ndarray:
    return np.asarray(log.time, dtype=float)


def zmp_figure(logs: dict[str, RunLog], scenario: str, path: Path) -> Path | None:
    """Figures 4, 8, 9: measured ZMP x/y of each controller against the planned ZMP."""
    if not logs:
        return None
    figure, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    reference_drawn = False
    for controller, log in logs.items():
        time = _time_of(log)
        for axis, name in enumerate("xy"):
            axes[axis].plot(time, log["zmp"][:, axis], color=CONTROLLER_COLOURS.get(controller), lw=0.8,
                            label=paper.CONTROLLER_LABELS.get(controller, controller))
            if not reference_drawn:
                axes[axis].plot(time, log["zmp_reference"][:, axis], "k--", lw=1.0, label="planned")
        reference_drawn = True
    for axis, name in enumerate("xy"):
        axes[axis].set_ylabel(f"ZMP {name} [m]")
        axes[axis].grid(alpha=0.3)
        # The measured ZMP of a nearly unloaded bouncing foot is metres away: keep the plan's range in view.
        planned = next(iter(logs.values()))["zmp_reference"][:, axis]
        low, high = float(np.nanmin(planned)), float(np.nanmax(planned))
        axes[axis].set_ylim(low - 0.15, high + 0.15)
    axes[0].legend(loc="upper left", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    figure.suptitle(f"ZMP estimation, {paper.SCENARIO_LABELS.get(scenario, scenario)}")
    return _save(figure, path)


def force_figure(logs: dict[str, RunLog], path: Path) -> Path | None:
    """Figure 5: vertical force on the left sole, one panel per controller."""
    if not logs:
        return None
    figure, axes = plt.subplots(len(logs), 1, figsize=(10, 2.2 * len(logs)), sharex=True, sharey=True, squeeze=False)
    for row, (controller, log) in enumerate(logs.items()):
        axis = axes[row, 0]
        axis.plot(_time_of(log), log["left_wrench"][:, 2], color=CONTROLLER_COLOURS.get(controller), lw=0.8)
        axis.set_ylabel("f_z [N]")
        axis.set_title(paper.CONTROLLER_LABELS.get(controller, controller), fontsize=9)
        axis.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    figure.suptitle("Z-axis left foot force, 20 cm steps")
    return _save(figure, path)


def walk60_figure(log: RunLog | None, path: Path) -> Path | None:
    """Figure 6: feet, CoM, DCM and ZMP of the 60 cm walk, x and y."""
    if log is None:
        return None
    time = _time_of(log)
    signals = [
        ("left foot", "left_position", "left_position_reference", "tab:blue"),
        ("right foot", "right_position", "right_position_reference", "tab:red"),
        ("CoM", "com", "com_reference", "black"),
        ("DCM", "dcm", "dcm_reference", "tab:purple"),
        ("ZMP", "zmp", "zmp_reference", "tab:green"),
    ]
    figure, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    for axis, name in enumerate("xy"):
        for label, measured, reference, colour in signals:
            axes[axis].plot(time, log[measured][:, axis], color=colour, lw=0.8, label=label)
            axes[axis].plot(time, log[reference][:, axis], color=colour, lw=0.8, ls="--")
        axes[axis].set_ylabel(f"{name} [m]")
        axes[axis].grid(alpha=0.3)
    axes[0].legend(loc="upper left", fontsize=8, ncol=5)
    axes[-1].set_xlabel("time [s] (dashed: planned)")
    figure.suptitle("Feet, CoM, DCM and ZMP of the 60 cm step walk (TSID torque)")
    return _save(figure, path)


def angular_momentum_figure(log: RunLog | None, path: Path) -> Path | None:
    """Figure 7: centroidal angular momentum of the 60 cm walk."""
    if log is None:
        return None
    time = _time_of(log)
    figure, axes = plt.subplots(3, 1, figsize=(10, 6), sharex=True)
    for axis, name in enumerate("xyz"):
        axes[axis].plot(time, log["angular_momentum"][:, axis], lw=0.8, label="measured")
        axes[axis].plot(time, log["angular_momentum_reference"][:, axis], "k--", lw=0.8, label="planned")
        axes[axis].set_ylabel(f"L_{name} [kg m²/s]")
        axes[axis].grid(alpha=0.3)
    axes[0].legend(loc="upper left", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    figure.suptitle("Angular momentum during the 60 cm step walk (TSID torque)")
    return _save(figure, path)


def _save(figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def make_figures(load: LogLoader, directory: Path) -> dict[str, Path]:
    """Figures 4-9 from the run logs ``load(scenario, controller)`` can provide."""

    def available(scenario: str) -> dict[str, RunLog]:
        logs = {}
        for controller in paper.CONTROLLERS:
            log = load(scenario, controller)
            if log is not None:
                logs[controller] = log
        return logs

    figures = {}
    walk20 = available("walk20")
    walk60 = load("walk60", "tsid-torque")
    made = {
        "fig4": zmp_figure(walk20, "walk20", directory / "fig4_zmp_walk20.png"),
        "fig5": force_figure(walk20, directory / "fig5_left_force_walk20.png"),
        "fig6": walk60_figure(walk60, directory / "fig6_walk60.png"),
        "fig7": angular_momentum_figure(walk60, directory / "fig7_angular_momentum_walk60.png"),
        "fig8": zmp_figure(available("platforms"), "platforms", directory / "fig8_zmp_platforms.png"),
        "fig9": zmp_figure(available("stairs"), "stairs", directory / "fig9_zmp_stairs.png"),
    }
    for name, path in made.items():
        if path is not None:
            figures[name] = path
    return figures


FIGURE_CAPTIONS = {
    "fig4": "Fig. 4: ZMP estimation of the 20 cm step walk",
    "fig5": "Fig. 5: Z-axis left foot force of the 20 cm step walk",
    "fig6": "Fig. 6: Feet, CoM, DCM and ZMP of the 60 cm step walk",
    "fig7": "Fig. 7: AM behaviour during the 60 cm step walk in torque",
    "fig8": "Fig. 8: ZMP estimation of the tilted platforms simulation",
    "fig9": "Fig. 9: ZMP estimation of stairs climbing",
}
TABLE_TITLES = ("TABLE II", "TABLE III", "TABLE IV", "TABLE V", "TABLE VI", "TABLE VII", "TABLE VIII")


def report_text(summaries: Summaries, figures: dict[str, Path], directory: Path, title: str, notes: list[str]) -> str:
    """The Markdown report."""
    lines = [f"# {title}", ""]
    lines += notes + [""] if notes else []
    lines += [
        "Cells read **ours (paper)**. `†`: the run did not complete (fell or stopped); its statistics cover it",
        "until it ended. Tracking errors are the absolute error's average, standard deviation and peak (m);",
        "ZMP errors are against the planned ZMP.",
        "",
    ]
    lines += findings_section(findings(summaries)) + [""]
    sections = [
        main_table(summaries),
        zmp_table(summaries, "walk20"),
        walk60_tracking_table(summaries),
        zmp_table(summaries, "platforms"),
        zmp_table(summaries, "stairs"),
        energy_table(summaries),
        passivity_table(summaries),
        compute_time_table(summaries),
        zmp_table(summaries, "walk20_fast"),
        zmp_desired_table(summaries),
        runs_table(summaries),
    ]
    lines += ["## Tables", ""]
    for section in sections:
        lines += section + [""]
    lines += ["## Figures", ""]
    for name, caption in FIGURE_CAPTIONS.items():
        if name in figures:
            lines += [f"![{caption}]({figures[name].relative_to(directory).as_posix()})", "", f"*{caption}*", ""]
        else:
            lines += [f"*{caption}: not drawn (its runs are missing)*", ""]
    problems = [(key, name, text) for key, s in sorted(summaries.items()) for name, text in s.problems.items()]
    if problems:
        lines += ["## Metrics that could not be computed", ""]
        lines += [f"- {s}/{c} {name}: {text}" for (s, c), name, text in problems]
    return "\n".join(lines) + "\n"


def write_report(
    summaries: Summaries,
    load: LogLoader,
    directory: Path,
    title: str = "talos-wbc: reproduction of the paper's evaluation",
    notes: list[str] | None = None,
) -> Path:
    """Write ``directory/report.md`` and its figures; returns the report's path."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    figures = make_figures(load, directory / "figures")
    path = directory / "report.md"
    temporary = path.with_name(".report.md.partial")
    temporary.write_text(report_text(summaries, figures, directory, title, notes or []))
    temporary.replace(path)
    return path
