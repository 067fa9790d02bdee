"""Jump planners behind one interface (:mod:`armswing.planning.interface`): a target in, a
plan that yields the phase references out; the registry of planners by name
(:mod:`armswing.planning.registry`); the F-SLIP planner's adapter (:mod:`armswing.planning.fslip`).
"""

from armswing.planning.interface import (
    FlightSample,
    JumpPlan,
    Planner,
    PlanTarget,
    SeriesPlanner,
    StanceSample,
    WholeBodyExtras,
)
from armswing.planning.registry import (
    DEFAULT_PLANNER,
    PLANNERS,
    check_planner_name,
    planner_named,
    planner_names,
)

__all__ = [
    "DEFAULT_PLANNER",
    "PLANNERS",
    "FlightSample",
    "JumpPlan",
    "PlanTarget",
    "Planner",
    "SeriesPlanner",
    "StanceSample",
    "WholeBodyExtras",
    "check_planner_name",
    "planner_named",
    "planner_names",
]
