"""Shared helpers of the control tests: random TALOS states and finite-difference derivatives."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from robot.talos import load_talos

FINITE_DIFFERENCE_STEP = 1e-6


def random_state(seed: int, spread: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    """A configuration near half-sitting (joints within limits) and a random velocity."""
    robot = load_talos()
    rng = np.random.default_rng(seed)
    q = robot.half_sitting.copy()
    q[:3] += rng.normal(0.0, 0.1, 3)
    rotation = pin.exp3(rng.normal(0.0, 0.3, 3))
    q[3:7] = pin.Quaternion(rotation).coeffs()
    joints = q[7:] + rng.normal(0.0, spread, 32)
    q[7:] = np.clip(joints, robot.limits.position_lower + 0.01, robot.limits.position_upper - 0.01)
    v = rng.normal(0.0, 0.5, robot.nv)
    return q, v


def along(q: np.ndarray, v: np.ndarray, time: float) -> np.ndarray:
    """``q (+) v t``: the configuration reached at constant velocity."""
    return pin.integrate(load_talos().model, q, v * time)


def central_difference(function, q: np.ndarray, v: np.ndarray, step: float = FINITE_DIFFERENCE_STEP) -> np.ndarray:
    """d/dt f(q (+) v t) at t = 0 (central difference)."""
    return (function(along(q, v, step)) - function(along(q, v, -step))) / (2.0 * step)
