"""The sagittal (side-view) camera that films a jump.

The camera is MuJoCo's free camera (``mjvCamera``, type ``mjCAMERA_FREE``): it looks
at the point ``lookat_in_world`` from ``distance_m`` away along the direction set by
its azimuth and elevation,

    forward_in_world = (cos(el) cos(az), cos(el) sin(az), sin(el)).

With azimuth 90 deg it looks along +y_world, so +x_world (the jump's direction) points
to the right of the image and a forward jump moves left to right. The camera tracks
the robot's CoM horizontally only: its look-at height stays fixed, so the jump's
height is seen against the floor and the image frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from armswing.errors import SimulationError


@dataclass(frozen=True)
class SagittalCamera:
    """Side-view camera settings.

    Attributes:
        distance_m: Distance from the look-at point to the camera [m].
        azimuth_deg: Azimuth [deg]; 90 looks along +y_world (jump goes left to right).
        elevation_deg: Elevation [deg]; negative looks slightly down.
        lookat_height_m: Height of the look-at point above the floor [m].
    """

    distance_m: float = 1.9
    azimuth_deg: float = 90.0
    elevation_deg: float = -6.0
    lookat_height_m: float = 0.58

    def __post_init__(self) -> None:
        if not self.distance_m > 0.0:
            raise SimulationError(f"camera distance_m={self.distance_m}: expected > 0")


def com_position_in_world(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """The whole robot's CoM [m] in the world frame, after ``data.qpos`` is set.

    Runs the kinematics and ``mj_comPos`` (not the dynamics) on ``data``.

    Returns:
        (3,) CoM position [m].
    """
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    return np.array(data.subtree_com[0])


def free_camera(camera: SagittalCamera, lookat_x_in_world_m: float) -> mujoco.MjvCamera:
    """The ``mjvCamera`` of ``camera`` looking at ``(x, 0, lookat_height_m)``.

    Args:
        camera: Camera settings.
        lookat_x_in_world_m: Horizontal (x) position of the look-at point [m].

    Returns:
        A free ``mjvCamera``.
    """
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = (lookat_x_in_world_m, 0.0, camera.lookat_height_m)
    cam.distance = camera.distance_m
    cam.azimuth = camera.azimuth_deg
    cam.elevation = camera.elevation_deg
    return cam
