"""Zero Moment Point and centre of pressure from contact wrenches.

For contact wrenches ``(f_i, tau_i)`` applied at points ``p_i`` (world frame, N
and N m), the total moment about the world origin is
``M = sum_i tau_i + p_i x f_i`` and the total force ``F = sum_i f_i``. The ZMP
on the horizontal plane ``z = h`` is the point where the horizontal moment
vanishes:

    x = (h F_x - M_y) / F_z,    y = (h F_y + M_x) / F_z.

The centre of pressure of one foot is the same construction in its sole frame
(h = 0), mapped back to the world. The planner computes its ZMP with this
function from planned wrenches and the evaluation from measured ones, on the
same documented plane.
"""

from __future__ import annotations

import numpy as np

MIN_NORMAL_FORCE = 1.0  # N; below it the ZMP is undefined and reported as NaN


def zmp_from_wrenches(
    points: np.ndarray, forces: np.ndarray, moments: np.ndarray, plane_height: float = 0.0
) -> np.ndarray:
    """ZMP (..., 3) on the plane ``z = plane_height``.

    ``points``, ``forces`` and ``moments`` have shape (..., k, 3): k wrenches
    applied at k points, optionally over leading time axes. Where the total
    normal force is below ``MIN_NORMAL_FORCE`` the result is NaN.
    """
    points = np.asarray(points, dtype=float)
    forces = np.asarray(forces, dtype=float)
    moments = np.asarray(moments, dtype=float)
    if points.ndim == 2:
        return _zmp_of_one_instant(points.tolist(), forces.tolist(), moments.tolist(), float(plane_height))
    total_force = forces.sum(axis=-2)
    # Only the horizontal moment about the origin is needed: (tau + p x f)_x and _y, written out
    # because np.cross costs ~15 us on the simulator's per-millisecond (2, 3) arrays.
    px, py, pz = points[..., 0], points[..., 1], points[..., 2]
    fx, fy, fz = forces[..., 0], forces[..., 1], forces[..., 2]
    moment_x = (moments[..., 0] + py * fz - pz * fy).sum(axis=-1)
    moment_y = (moments[..., 1] + pz * fx - px * fz).sum(axis=-1)
    normal = total_force[..., 2]
    valid = normal > MIN_NORMAL_FORCE
    safe = np.where(valid, normal, 1.0)
    zmp = np.empty(total_force.shape)
    zmp[..., 0] = (plane_height * total_force[..., 0] - moment_y) / safe
    zmp[..., 1] = (plane_height * total_force[..., 1] + moment_x) / safe
    zmp[..., 2] = plane_height
    zmp[~valid] = np.nan
    return zmp


def _zmp_of_one_instant(points: list, forces: list, moments: list, plane_height: float) -> np.ndarray:
    """The same formula on one instant's k wrenches in Python floats.

    The simulator asks for one ZMP per control period; on (2, 3) arrays numpy's per-call
    overhead made the vectorised form cost ~12 us against ~2 us for this loop.
    """
    total_x = total_y = total_z = moment_x = moment_y = 0.0
    for (px, py, pz), (fx, fy, fz), (mx, my, _) in zip(points, forces, moments):
        total_x += fx
        total_y += fy
        total_z += fz
        moment_x += mx + py * fz - pz * fy
        moment_y += my + pz * fx - px * fz
    if not total_z > MIN_NORMAL_FORCE:
        return np.full(3, np.nan)
    return np.array(
        [(plane_height * total_x - moment_y) / total_z, (plane_height * total_y + moment_x) / total_z, plane_height]
    )


def centre_of_pressure(
    sole_rotation: np.ndarray, sole_position: np.ndarray, force: np.ndarray, moment: np.ndarray
) -> np.ndarray:
    """Centre of pressure (world, m) of one foot from its wrench at the sole origin (world frame).

    NaN when the normal force along the sole's z axis is below ``MIN_NORMAL_FORCE``. In Python
    floats: the simulator asks for two per control period, on 3-vectors.
    """
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = sole_rotation.tolist()
    fx, fy, fz = force.tolist()
    mx, my, mz = moment.tolist()
    local_normal = r02 * fx + r12 * fy + r22 * fz  # R^T f, z component
    if not local_normal >= MIN_NORMAL_FORCE:
        return np.full(3, np.nan)
    # the CoP in the sole frame is (-m_y, m_x, 0) / f_z with m = R^T moment
    local_x = -(r01 * mx + r11 * my + r21 * mz) / local_normal
    local_y = (r00 * mx + r10 * my + r20 * mz) / local_normal
    px, py, pz = sole_position.tolist()
    return np.array(
        [px + r00 * local_x + r01 * local_y, py + r10 * local_x + r11 * local_y, pz + r20 * local_x + r21 * local_y]
    )
