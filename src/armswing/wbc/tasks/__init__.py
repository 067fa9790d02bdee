"""Tasks of the whole-body controller, each a small class giving J, Jdot v and a_c."""

from armswing.wbc.tasks.base import Task, TaskKind
from armswing.wbc.tasks.com import ComTask
from armswing.wbc.tasks.frame import (
    FootLevelTask,
    FootTask,
    OrientationTask,
    TorsoLevelTask,
    TorsoPitchBoundTask,
)
from armswing.wbc.tasks.momentum import CentroidalPitchMomentumTask
from armswing.wbc.tasks.posture import JointTask, PostureTask

__all__ = [
    "CentroidalPitchMomentumTask",
    "ComTask",
    "FootLevelTask",
    "FootTask",
    "JointTask",
    "OrientationTask",
    "PostureTask",
    "Task",
    "TaskKind",
    "TorsoLevelTask",
    "TorsoPitchBoundTask",
]
