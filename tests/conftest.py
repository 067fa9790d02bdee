"""Shared fixtures: the robots are loaded once per test session."""

from __future__ import annotations

import pytest

from armswing.robot.config import ROBOTS_DIR
from armswing.robot.robot import Robot, load_robot


@pytest.fixture(scope="session")
def purple() -> Robot:
    return load_robot()


@pytest.fixture(scope="session")
def minibiped() -> Robot:
    return load_robot(ROBOTS_DIR / "minibiped" / "minibiped.toml")
