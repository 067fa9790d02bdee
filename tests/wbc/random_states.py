"""Seeded random robot states near the standing and crouch postures, for the WBC tests."""

from __future__ import annotations

import zlib

import numpy as np

from armswing.robot.robot import Robot
from armswing.wbc import RobotState


def random_state(robot: Robot, rng: np.random.Generator, tilt: float = 0.05) -> RobotState:
    """The standing or crouch posture moved a little (base, attitude up to ``tilt``, joints),
    with a random velocity."""
    q = robot.posture("crouch" if rng.random() < 0.5 else "standing").copy()
    q[:3] += rng.normal(scale=0.05, size=3)
    quat = np.array([0.0, 0.0, 0.0, 1.0]) + rng.normal(scale=tilt, size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    q[7:] += rng.normal(scale=0.1, size=robot.nu)
    return RobotState(robot, q, rng.normal(scale=0.5, size=robot.nv))


def rng_for(name: str) -> np.random.Generator:
    """A generator seeded by ``name`` (CRC-32: the same in every process, unlike ``hash``)."""
    return np.random.default_rng(zlib.crc32(name.encode()))
