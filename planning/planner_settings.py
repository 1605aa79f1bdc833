"""Planner parameters as typed dataclasses, one per planner a scenario can name.

The scenario loader validates a ``[planner]`` table against the fields of the
dataclass registered under its ``name``: unknown keys and wrong types are refused,
missing keys take the defaults below. Units are SI (s, m, N, rad) unless a field
name says otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass, fields


@dataclass(frozen=True)
class ZmpPreviewSettings:
    """Kajita 2003 preview control with the multibody dynamic filter."""

    preview_horizon: float = 1.6  # s
    zmp_weight: float = 1.0  # Q on the ZMP error (m^-2)
    jerk_weight: float = 1e-6  # R on the CoM jerk
    sample_period: float = 0.005  # s, the preview controller's period
    swing_apex_height: float = 0.05  # m above the line joining lift-off and touch-down
    dynamic_filter: bool = True
    filter_iterations: int = 1
    stored_period: float = 0.01  # s, the period the reference is stored at (resampled to 1 kHz on load)


@dataclass(frozen=True)
class CentroidalSettings:
    """Centroidal trajectory optimisation (Ponton et al. 2018), filled in by the multi-contact planner."""

    time_step: float = 0.05  # s, knot spacing of the time grid
    friction: float = 0.3  # friction coefficient used by the planner (below the terrain's)
    cone_faces: int = 4
    trust_region_threshold: float = 0.15  # raised to the iteration number
    refinements: int = 2
    soft_constraint_weight: float = 1e4
    swing_apex_height: float = 0.10  # m above the higher of the two surfaces
    swing_clearance: float = 0.05  # m above step edges and platform rims
    max_com_to_ankle: float = 0.95  # m, reach upper bound
    min_com_to_ankle: float = 0.55  # m, reach lower bound
    whole_body_iterations: int = 1
    stored_period: float = 0.01  # s


PLANNER_SETTINGS: dict[str, type] = {
    "zmp_preview": ZmpPreviewSettings,
    "centroidal": CentroidalSettings,
}


def settings_field_types(settings_type: type) -> dict[str, type]:
    """Field name -> Python type of a settings dataclass (for validation)."""
    return {field.name: type(field.default) for field in fields(settings_type)}
