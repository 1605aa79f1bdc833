"""The paper's metrics, each a function of a run log (``sim.run_log.RunLog``).

- ``tracking_error``: ZMP, CoM and feet errors (average, std, peak per axis), Tables II-V;
- ``mechanical_work``: E_m, E_m+, C_et, C_mt (Eq. 10), Table VI;
- ``passivity_gait_measure``: PGM per gait phase (Eq. 11-12), Table VII;
- ``compute_time``: per-step controller time (average, peak), Table VIII;
- ``fall``: whether and when the robot fell;
- ``energy_balance``: the plant's energy balance (actuator and contact work against the robot's energy);
- ``energy_breakdown``: the actuator work per joint group and gait phase, the swing ankle's spectrum;
- ``walk_check``: mean CoM error and landing errors, the closed-loop acceptance of ``talos-wbc check``.
"""

from pipelines.evaluation.metrics.compute_time import ComputeTime, compute_time
from pipelines.evaluation.metrics.fall import FallAssessment, assess_fall
from pipelines.evaluation.metrics.mechanical_work import MechanicalWork, mechanical_work
from pipelines.evaluation.metrics.passivity_gait_measure import PassivityGaitMeasure, passivity_gait_measure
from pipelines.evaluation.metrics.run_signals import MetricError
from pipelines.evaluation.metrics.tracking_error import TrackingError, body_tracking_error, zmp_error

__all__ = [
    "ComputeTime",
    "FallAssessment",
    "MechanicalWork",
    "MetricError",
    "PassivityGaitMeasure",
    "TrackingError",
    "assess_fall",
    "body_tracking_error",
    "compute_time",
    "mechanical_work",
    "passivity_gait_measure",
    "zmp_error",
]
