"""Whole-body jump optimisation over a sagittal rigid-body model (issue 24, item 1).

- :mod:`armswing.wholebody.model`: :class:`SagittalModel`, the planar merged model of a
  robot's Pinocchio model, in CasADi (why planar: its docstring).
- :mod:`armswing.wholebody.rows`: phases, objectives, settings, the torque-speed rows.
- :mod:`armswing.wholebody.transcription`: the trapezoidal program (push-off flat and on
  the toe, flight, landing), its constraints as named row blocks, IPOPT.
- :mod:`armswing.wholebody.guess`: the first guess from the F-SLIP plan.
- :mod:`armswing.wholebody.planner`: :class:`WholeBodyPlanner` -> :class:`WholeBodyPlan`.
- :mod:`armswing.wholebody.plan`: the plan and its sampling.
- :mod:`armswing.wholebody.decomposition`: what arm swing buys, AS minus NAS.
"""

from armswing.wholebody.model import SagittalModel
from armswing.wholebody.plan import WholeBodyPlan, WholeBodySample, joint_work_j
from armswing.wholebody.planner import InvalidWholeBodyTargetError, WholeBodyPlanner
from armswing.wholebody.transcription import Objective, WholeBodySettings

__all__ = [
    "InvalidWholeBodyTargetError",
    "Objective",
    "SagittalModel",
    "WholeBodyPlan",
    "WholeBodyPlanner",
    "WholeBodySample",
    "WholeBodySettings",
    "joint_work_j",
]
