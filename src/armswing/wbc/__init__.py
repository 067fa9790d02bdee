"""Whole-body QP controller of paper sec. IV: state, tasks, constraints, QP, per-phase controllers."""

from armswing.wbc.config import (
    ContactConfig,
    JointHoldConfig,
    JointLimitConfig,
    TaskGains,
    WbcConfig,
)
from armswing.wbc.contacts import ContactGeometry, ContactSet
from armswing.wbc.controllers import (
    BOTH_FEET,
    NO_FEET,
    RELEASED,
    SOLVED_STATUSES,
    ControllerEvent,
    FlightController,
    JumpingController,
    LandingController,
    PhaseController,
    PointReference,
    References,
    StandingController,
)
from armswing.wbc.profiles import (
    CONTROLLER_PHASES,
    EXTRA_TASKS,
    PAPER_TASKS,
    PROFILES,
    ControllerProfile,
    PhaseWbc,
)
from armswing.wbc.qp import QpProblem, WbcSolution, WholeBodyQp
from armswing.wbc.state import RobotState

__all__ = [
    "BOTH_FEET",
    "CONTROLLER_PHASES",
    "EXTRA_TASKS",
    "NO_FEET",
    "PAPER_TASKS",
    "PROFILES",
    "RELEASED",
    "SOLVED_STATUSES",
    "ContactConfig",
    "ContactGeometry",
    "ContactSet",
    "ControllerEvent",
    "ControllerProfile",
    "FlightController",
    "JointHoldConfig",
    "JointLimitConfig",
    "JumpingController",
    "LandingController",
    "PhaseController",
    "PhaseWbc",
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
