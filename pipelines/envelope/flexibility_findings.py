"""The paper's section VII on the hip flexibility, decided on the envelope's two hip axes.

Section VII says that torque control takes the unmodelled hip flexibility as an external disturbance, and
that for every controller the flexibility must be identified and taken into account ([36]). On the hip
axes (``pipelines.envelope.axes``; value c = 1/K in mrad/(N m), larger is softer) the limit of a search is
the softest hips a controller walked, and the search's failure is the stiffest it did not:

- **disturbance** (``hip_stiffness_uncompensated``): reproduced when TSID torque's limit is strictly
  softer than both position schemes' (a search that fails at the rigid end has no limit and goes
  nowhere); undecided while one of the three searches is missing or unfinished.
- **compensated** (``hip_stiffness``): reproduced when every controller walked hips at least as soft as
  the robot's softer one (``ROBOT_HIP_STIFFNESS``, 2200 N m/rad: Villa's left hip, c = 0.4545), so that,
  success being monotonic along the axis, each walks the robot's hips; not reproduced when a
  controller failed at a value no softer than that; undecided when a bracket [limit, failure] still
  straddles it or a search is missing.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pipelines.envelope.axes import HIP_PROFILE, hip_text
from pipelines.evaluation.findings import Finding
from pipelines.evaluation.paper_results import CONTROLLER_LABELS as LABELS
from pipelines.evaluation.paper_results import CONTROLLERS
from sim.profiles import profile_settings

if TYPE_CHECKING:  # the driver's types; the driver does not import the report
    from pipelines.envelope.search import SearchJob

# N m/rad, the softest axis of the hip profile's own hips (talos: Villa's 2200 on the left)
ROBOT_HIP_STIFFNESS = float(profile_settings(HIP_PROFILE).plant.hip_flexibility.axis_stiffness().min())
ROBOT_HIP_COMPLIANCE = 1.0e3 / ROBOT_HIP_STIFFNESS  # mrad/(N m), its value on the hip axes


def _searches(jobs: list[SearchJob], axis: str) -> dict[str, SearchJob] | None:
    """The three controllers' finished searches along ``axis`` on the hip profile, or None."""
    found = {j.controller: j for j in jobs if j.axis.name == axis and j.profile == HIP_PROFILE}
    if any(c not in found or found[c].search.outcome == "running" for c in CONTROLLERS):
        return None
    return {c: found[c] for c in CONTROLLERS}


def _limit(job: SearchJob) -> str:
    search = job.search
    if search.limit is None:
        return "fails rigid"
    failure = search.failure_trial
    return hip_text(search.limit) + ("" if failure is None else f" (fails at {hip_text(failure.value)})")


def _evidence(searches: dict[str, SearchJob]) -> str:
    return ", ".join(f"{LABELS[c]} {_limit(j)}" for c, j in searches.items())


def disturbance_finding(jobs: list[SearchJob]) -> Finding:
    claim = "Torque control takes the unmodelled hip flexibility as an external disturbance (Section VII)"
    test = ("uncompensated (hip_stiffness_uncompensated), TSID torque walks strictly softer hips than IK and "
            "TSID position")
    searches = _searches(jobs, "hip_stiffness_uncompensated")
    if searches is None:
        return Finding(claim, test, "-", None)
    limits = {c: (-1.0 if j.search.limit is None else j.search.limit) for c, j in searches.items()}
    verdict = limits["tsid-torque"] > max(limits["ik"], limits["tsid-position"])
    return Finding(claim, test, _evidence(searches), verdict)


def compensated_finding(jobs: list[SearchJob]) -> Finding:
    claim = ("With the hip flexibility identified and compensated, every controller walks the robot's hips "
             "(Section VII, [36])")
    test = (f"compensated (hip_stiffness), each controller walks hips at least as soft as "
            f"{ROBOT_HIP_STIFFNESS:.0f} N m/rad")
    searches = _searches(jobs, "hip_stiffness")
    if searches is None:
        return Finding(claim, test, "-", None)
    verdicts = []
    for job in searches.values():
        search = job.search
        failure = search.failure_trial
        if search.limit is not None and search.limit >= ROBOT_HIP_COMPLIANCE:
            verdicts.append(True)
        elif failure is not None and failure.value <= ROBOT_HIP_COMPLIANCE:
            verdicts.append(False)
        else:  # the bracket straddles the robot's value
            verdicts.append(None)
    verdict = False if False in verdicts else (None if None in verdicts else True)
    return Finding(claim, test, _evidence(searches), verdict)


def flexibility_findings(jobs: list[SearchJob]) -> list[Finding]:
    """Section VII's two claims on the hip axes (empty when neither hip axis was searched)."""
    if not any(j.axis.name.startswith("hip_stiffness") for j in jobs):
        return []
    return [disturbance_finding(jobs), compensated_finding(jobs)]

