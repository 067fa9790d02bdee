"""Simulation: backend interface, MuJoCo and mock backends (the actuator model they apply
is :mod:`armswing.robot.actuator`)."""

from armswing.sim.backend import Backend, Observation, Push
from armswing.sim.loop import Policy, run_closed_loop
from armswing.sim.mock_backend import MockBackend
from armswing.sim.mujoco_backend import MujocoBackend, SimConfig, standing_on_ground

__all__ = [
    "Backend",
    "MockBackend",
    "MujocoBackend",
    "Observation",
    "Policy",
    "Push",
    "SimConfig",
    "run_closed_loop",
    "standing_on_ground",
]
