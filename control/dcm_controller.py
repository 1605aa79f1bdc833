"""DCM proportional-integral controller (Eq. 3) with the leaky integrator used on TALOS.

    z* = z_ref - (1 + K_p/omega) (xi_ref - xi) + (K_z/omega) (z_ref - z) - (K_i/omega) I

with ``I`` the leaky integral of the DCM error,
``I_{k+1} = (1 - lambda dt) I_k + (xi_ref - xi) dt`` (``lambda`` the leak rate,
1/s, which bounds the wind-up of the integral during long single supports).
Horizontal components only (x, y); ``z*`` keeps the height of ``z_ref``.
Eq. 3 prints ``K_i`` on the ZMP term; Table I lists a separate ``K_z,dcm`` (=1),
which we use there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from control.gains import StabilizerGains


@dataclass
class DCMController:
    gains: StabilizerGains
    omega: float  # sqrt(g / c_z), 1/s
    period: float  # s
    integral: np.ndarray = field(default_factory=lambda: np.zeros(2))

    def reset(self) -> None:
        self.integral = np.zeros(2)

    def desired_zmp(
        self, zmp_reference: np.ndarray, dcm_reference: np.ndarray, dcm: np.ndarray, zmp: np.ndarray
    ) -> np.ndarray:
        """``z*`` (3,) from the references and the measured DCM and ZMP (all world, m)."""
        g, omega, dt = self.gains, self.omega, self.period
        # Per axis in Python floats: the same operations, in the same order, as on (2,) arrays.
        zmp_x, zmp_y = float(zmp[0]), float(zmp[1])
        measured = math.isfinite(zmp_x) and math.isfinite(zmp_y)
        proportional = 1.0 + g.dcm_proportional / omega
        zmp_gain, integral_gain = g.dcm_zmp / omega, g.dcm_integral / omega
        leak = 1.0 - g.integral_leak_rate * dt
        desired = np.array(zmp_reference, dtype=float)
        integral = [0.0, 0.0]
        for axis, measured_zmp in ((0, zmp_x), (1, zmp_y)):
            reference = float(zmp_reference[axis])
            dcm_error = float(dcm_reference[axis]) - float(dcm[axis])
            zmp_error = reference - measured_zmp if measured else 0.0
            previous = float(self.integral[axis])
            desired[axis] = reference - proportional * dcm_error + zmp_gain * zmp_error - integral_gain * previous
            integral[axis] = leak * previous + dcm_error * dt
        self.integral = np.array(integral)
        return desired
