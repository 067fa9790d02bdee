"""F-SLIP model (paper sec. II-A, eqs. 1-4) and the three-phase jump planner (sec. III).

- :mod:`armswing.fslip.model`: eqs. (1)-(4) as pure functions (NumPy and CasADi).
- :mod:`armswing.fslip.params`: :class:`FslipParams` from a Robot, :class:`PlannerSettings`.
- :mod:`armswing.fslip.transcription`: the stance-phase NLPs (trapezoidal collocation).
- :mod:`armswing.fslip.flight`: ballistic flight and the capture-point landing (eqs. 12-13).
- :mod:`armswing.fslip.planner`: :class:`JumpPlanner` -> :class:`Plan`.
- :mod:`armswing.fslip.plan`: the :class:`Plan` (sampling, save/load).
- :mod:`armswing.fslip.plot`: a figure of a plan's trajectories.

``armswing plan`` (:mod:`armswing.cli.plan`) plans one jump from the command line.
"""

from armswing.fslip.params import FslipParams, PlannerSettings, fslip_params_from_robot
from armswing.fslip.plan import Plan, PlanSample, StanceTrajectory
from armswing.fslip.planner import (
    InvalidJumpTargetError,
    JumpPlanner,
    JumpTarget,
    ReachableRange,
    plan_jump,
    reachable_range,
)

__all__ = [
    "FslipParams",
    "InvalidJumpTargetError",
    "JumpPlanner",
    "JumpTarget",
    "Plan",
    "PlanSample",
    "PlannerSettings",
    "ReachableRange",
    "StanceTrajectory",
    "fslip_params_from_robot",
    "plan_jump",
    "reachable_range",
]
