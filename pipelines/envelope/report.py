"""The envelope's report: ``envelope.md`` (tables), ``envelope.json`` and one bar chart per profile
``envelope_PROFILE.png`` (``OUTPUT_NAMES``), each written atomically (``planning.atomic_file``)."""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from typing import TYPE_CHECKING

from pipelines.envelope.axes import Axis
from pipelines.envelope.flexibility_findings import flexibility_findings
from pipelines.envelope.limit_search import SuccessCriterion
from planning.atomic_file import atomic_path, write_text_atomically

if TYPE_CHECKING:  # the driver's types; the driver does not import the report
    from pipelines.envelope.search import EnvelopeResult, SearchJob

CONTROLLER_LABELS = {"ik": "IK", "tsid-position": "TSID position", "tsid-torque": "TSID torque"}
OUTPUT_NAMES = ("envelope.md", "envelope.json", "envelope_{profile}.png")  # in the output directory
DIGITS = {"m": 3, "s": 3, "deg": 1, "": 2, "N": 0, "kg": 1, "mrad/(N m)": 4}  # decimals shown per unit


def _number(axis: Axis, value: float) -> str:
    """A number in the axis's unit (a value or a tolerance)."""
    return f"{value:.{DIGITS.get(axis.unit, 3)}f} {axis.unit}".strip()


def _text(axis: Axis, value: float | None) -> str:
    """A value of the axis as the axis writes it (``Axis.display``) or with its unit; ``none`` for no value."""
    if value is None:
        return "none"
    return axis.display(value) if axis.display is not None else _number(axis, value)


def _axes_on(jobs: list[SearchJob], axes: list[Axis], profile: str) -> list[Axis]:
    """The axes searched on ``profile`` (an axis with its own profile is searched on that one only)."""
    return [a for a in axes if any(j.profile == profile and j.axis.name == a.name for j in jobs)]


# ---------------------------------------------------------------------------------------------- report


def job_summary(job: SearchJob) -> dict:
    search = job.search
    limit_trial, failure = search.limit_trial, search.failure_trial
    return {
        "profile": job.profile,
        "controller": job.controller,
        "axis": job.axis.name,
        "unit": job.axis.unit,
        "easy": job.axis.easy,
        "hard": job.axis.hard,
        "tolerance": search.tolerance,
        "outcome": search.outcome,
        "limit": search.limit,
        "limit_text": _text(job.axis, search.limit),  # as the tables write it (the hip axes: the stiffness)
        "limit_run": limit_trial.details if limit_trial else None,
        "next_failure": None if failure is None else {"value": failure.value, "reason": failure.reason,
                                                      **failure.details},
        "planner_limit": search.planner_limit,
        "runs": len(search.trials),
        "trials": [{"value": t.value, "success": t.success, "reason": t.reason} for t in search.trials],
    }


def _further(axis: Axis, a: float | None, b: float | None) -> bool:
    """Does limit ``a`` go further than ``b`` along ``axis``?"""
    if a is None:
        return False
    if b is None:
        return True
    return a > b if axis.hard > axis.easy else a < b


def furthest(jobs: list[SearchJob], axis: Axis, profile: str) -> list[str]:
    candidates = [j for j in jobs if j.axis.name == axis.name and j.profile == profile]
    best: list[SearchJob] = []
    for job in candidates:
        if not best or _further(axis, job.search.limit, best[0].search.limit):
            best = [job]
        elif job.search.limit == best[0].search.limit:
            best.append(job)
    if not best or best[0].search.limit is None:
        return []
    return [CONTROLLER_LABELS.get(j.controller, j.controller) for j in best]


def _tolerance(jobs, axis: Axis) -> float:
    return next(j.search.tolerance for j in jobs if j.axis.name == axis.name)


def _limit_cell(job: SearchJob) -> str:
    search, axis = job.search, job.axis
    if search.outcome == "running":
        if not search.trials:
            return "not run"
        bad = search.failure_trial
        return (f"unfinished: >= {_text(axis, search.limit)}" if search.limit is not None else "unfinished") + (
            f", fails at {_text(axis, bad.value)}" if bad is not None else "")
    if search.outcome == "beyond_range":
        return f">= {_text(axis, search.limit)}"
    if search.outcome == "below_range":
        return f"fails at {_text(axis, axis.easy)}"
    return _text(axis, search.limit)


def write_report(result: EnvelopeResult, criterion: SuccessCriterion, output: Path, command: str,
                 load: str = "") -> tuple[Path, Path, list[Path]]:
    """``envelope.md``, ``envelope.json`` and one bar chart per profile in ``output``."""
    jobs = result.jobs
    profiles = list(dict.fromkeys(j.profile for j in jobs))
    controllers = list(dict.fromkeys(j.controller for j in jobs))
    axes = list({j.axis.name: j.axis for j in jobs}.values())
    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    lines = [
        "# Capability envelope",
        "",
        f"Command: `{command}` ({stamp}{'; ' + load if load else ''}).",
        f"Success: {criterion.describe()}. Bisection from each axis's easy end to its hard end; "
        "'>= x' = the hard end succeeds, 'fails at x' = the easy end fails.",
        f"{result.runs} runs ({result.computed} computed, {result.runs - result.computed} from the cache), "
        f"wall time {result.wall_time / 60:.1f} min, summed run time {result.run_wall_time / 60:.1f} min.",
        "",
    ]
    if result.interrupted:
        lines[-1:-1] = [f"**Partial**: {result.interrupted}; unfinished searches show their bracket so far."]
    for profile in profiles:
        shown = _axes_on(jobs, axes, profile)
        lines += [f"## Profile `{profile}`", "", "| controller | " + " | ".join(
            f"{a.name} [{_text(a, a.easy)} -> {_text(a, a.hard)}, tol {_number(a, _tolerance(jobs, a))}]"
            for a in shown) + " |", "| --- " * (len(shown) + 1) + "|"]
        for controller in controllers:
            cells = []
            for axis in shown:
                job = next(j for j in jobs if (j.profile, j.controller, j.axis.name) == (profile, controller, axis.name))
                cells.append(_limit_cell(job))
            lines.append(f"| {CONTROLLER_LABELS.get(controller, controller)} | " + " | ".join(cells) + " |")
        lines += ["", "| axis | furthest | the paper predicts |", "| --- | --- | --- |"]
        for axis in shown:
            unfinished = any(j.search.outcome == "running" for j in jobs if j.axis.name == axis.name and j.profile == profile)
            best = ", ".join(furthest(jobs, axis, profile)) or "none succeeds"
            lines.append(f"| {axis.name} | {best + (' (searches unfinished)' if unfinished else '')} | "
                         f"{axis.paper_prediction} |")
        lines += ["", "| controller | axis | limit | run at the limit | next value: why it failed | planner's limit | runs |",
                  "| --- | --- | --- | --- | --- | --- | --- |"]
        for job in (j for j in jobs if j.profile == profile):
            search, axis = job.search, job.axis
            at = search.limit_trial
            at_text = "-" if at is None else (
                f"`{at.details.get('run', '')}`: CoM {100 * at.details.get('mean_com_error', 0):.2f} cm, "
                f"worst landing {100 * at.details.get('worst_landing_error', 0):.2f} cm")
            failure = search.failure_trial
            failure_text = "-" if failure is None else f"{_text(axis, failure.value)}: {failure.reason}"
            planner = "-" if search.planner_limit is None else f"refuses {_text(axis, search.planner_limit)}"
            lines.append(f"| {CONTROLLER_LABELS.get(job.controller, job.controller)} | {axis.name} | "
                         f"{_limit_cell(job)} | {at_text} | {failure_text.replace('|', '/')} | {planner} | "
                         f"{len(search.trials)} |")
        lines.append("")
    findings = flexibility_findings(jobs)
    if findings:
        lines += ["## The paper's section VII on the hip axes", ""]
        lines += [f"- **{f.verdict}**: {f.claim}. Test: {f.test}. Ours: {f.evidence}." for f in findings] + [""]
    markdown = write_text_atomically(output / "envelope.md", "\n".join(lines) + "\n")
    data = {
        "command": command, "date": stamp, "load": load, "criterion": dataclasses.asdict(criterion),
        "runs": result.runs, "computed": result.computed,
        "findings": [dataclasses.asdict(f) | {"verdict": f.verdict} for f in findings], "wall_time": result.wall_time,
        "run_wall_time": result.run_wall_time, "interrupted": result.interrupted, "searches": [job_summary(j) for j in jobs],
        "axes": {a.name: {"label": a.label, "unit": a.unit, "easy": a.easy, "hard": a.hard,
                          "paper_value": a.paper_value, "paper_prediction": a.paper_prediction} for a in axes},
    }
    json_path = write_text_atomically(output / "envelope.json", json.dumps(data, indent=1, default=str))
    figures = [plot_profile(jobs, profile, _axes_on(jobs, axes, profile), controllers, output / f"envelope_{profile}.png")
               for profile in profiles]
    return markdown, json_path, figures


def plot_profile(jobs, profile: str, axes: list[Axis], controllers: list[str], path: Path) -> Path:
    """One bar chart: per axis, how far along [easy, hard] each controller's limit goes (0 = easy end, 1 = hard)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    colours = {"ik": "#4c72b0", "tsid-position": "#dd8452", "tsid-torque": "#55a868"}
    figure, axis_plot = plt.subplots(figsize=(max(6.0, 1.3 * len(axes) + 2), 4.2))
    width = 0.8 / max(len(controllers), 1)
    positions = np.arange(len(axes))
    for index, controller in enumerate(controllers):
        heights, labels = [], []
        for axis in axes:
            job = next(j for j in jobs if (j.profile, j.controller, j.axis.name) == (profile, controller, axis.name))
            limit = job.search.limit
            fraction = 0.0 if limit is None else (limit - axis.easy) / (axis.hard - axis.easy)
            heights.append(fraction)
            labels.append(_limit_cell(job).replace(" ", "\n", 1) if limit is not None else "none")
        bars = axis_plot.bar(positions + (index - (len(controllers) - 1) / 2) * width, heights, width,
                             label=CONTROLLER_LABELS.get(controller, controller), color=colours.get(controller))
        for bar, label in zip(bars, labels):
            axis_plot.text(bar.get_x() + bar.get_width() / 2, bar.get_height() + 0.02, label, ha="center",
                           va="bottom", fontsize=6)
    axis_plot.set_xticks(positions)
    axis_plot.set_xticklabels([f"{a.name}\n{_text(a, a.easy)} -> {_text(a, a.hard)}" for a in axes],
                              fontsize=7)
    axis_plot.set_ylim(0, 1.25)
    axis_plot.set_ylabel("limit, fraction of the axis range (1 = hard end)")
    axis_plot.set_title(f"Capability envelope, profile '{profile}'")
    axis_plot.legend(fontsize=8, loc="upper right")
    figure.tight_layout()
    try:
        with atomic_path(path) as temporary:
            figure.savefig(temporary, dpi=120)
    finally:
        plt.close(figure)
    return path


