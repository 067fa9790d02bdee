"""Simulation: backend interface, MuJoCo and mock backends, actuator model."""

from armswing.sim.actuator import ActuatorConfig, ActuatorModel
from armswing.sim.backend import Backend, Observation, Push
from armswing.sim.loop import Policy, run_closed_loop
from armswing.sim.mock_backend import MockBackend
from armswing.sim.mujoco_backend import MujocoBackend, SimConfig, standing_on_ground

__all__ = [
    "ActuatorConfig",
    "ActuatorModel",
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
