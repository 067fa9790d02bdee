"""Whole-body QP controller of paper sec. IV: state, tasks, constraints, QP, per-phase controllers."""

from armswing.wbc.config import ContactConfig, JointLimitConfig, TaskGains, WbcConfig
from armswing.wbc.contacts import ContactGeometry, ContactSet
from armswing.wbc.controllers import (
    BOTH_FEET,
    NO_FEET,
    ControllerEvent,
    FlightController,
    JumpingController,
    LandingController,
    PhaseController,
    PointReference,
    References,
    StandingController,
)
from armswing.wbc.qp import QpProblem, WbcSolution, WholeBodyQp
from armswing.wbc.state import RobotState

__all__ = [
    "BOTH_FEET",
    "NO_FEET",
    "ContactConfig",
    "ContactGeometry",
    "ContactSet",
    "ControllerEvent",
    "FlightController",
    "JointLimitConfig",
    "JumpingController",
    "LandingController",
    "PhaseController",
    "PointReference",
    "QpProblem",
    "References",
    "RobotState",
    "StandingController",
    "TaskGains",
    "WbcConfig",
    "WbcSolution",
    "WholeBodyQp",
]
