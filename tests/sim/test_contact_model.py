"""One contact model: a force the WBC's friction constraint admits sticks in MuJoCo.

A sole with the robot's corner contacts (the same sphere radius, friction and cone as the
simulated robot) is loaded by its weight and pushed along the ground. A tangential force
on the boundary of the QP's friction constraint (``|f_x| + |f_y| = mu f_z``, in any
direction) does not slide; the old square pyramid's corner (``|f_x| = |f_y| = mu f_z``),
which that constraint no longer admits, does.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from armswing.robot.mujoco_model import CORNER_SPHERE_RADIUS_M, build_mujoco_spec
from armswing.robot.robot import Robot

MASS_KG = 10.0
PUSH_S = 0.3


def _sole_model(robot: Robot) -> mujoco.MjModel:
    """A free sole with the robot's corner spheres on the robot's floor and options."""
    spec = build_mujoco_spec(robot)
    floor = next(g for g in spec.geoms if g.type == mujoco.mjtGeom.mjGEOM_PLANE)
    sole = spec.worldbody.add_body(name="test_sole", pos=[3.0, 3.0, 0.0])
    sole.add_freejoint()
    sole.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.05, 0.03, 0.01], pos=[0, 0, 0.05],
                  mass=MASS_KG, contype=0, conaffinity=0)  # fmt: skip
    for corner in robot.config.corners_in_foot_m:
        sole.add_geom(
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[CORNER_SPHERE_RADIUS_M, 0, 0],
            pos=(corner + np.array([0.0, 0.0, CORNER_SPHERE_RADIUS_M])).tolist(),
            contype=1,
            conaffinity=0,
            condim=3,
            friction=list(floor.friction),
            mass=0.0,
        )
    return spec.compile()


def _slide_m(robot: Robot, tangential_over_normal: np.ndarray) -> float:
    """Horizontal travel of the sole [m] under a constant push of (f_x, f_y) = ratio m g."""
    model = _sole_model(robot)
    data = mujoco.MjData(model)
    body = model.body("test_sole").id
    mujoco.mj_forward(model, data)
    for _ in range(int(0.2 / model.opt.timestep)):  # settle on the floor
        mujoco.mj_step(model, data)
    start = data.xpos[body].copy()
    weight = MASS_KG * -model.opt.gravity[2]
    data.xfrc_applied[body, :2] = tangential_over_normal * weight
    for _ in range(int(PUSH_S / model.opt.timestep)):
        mujoco.mj_step(model, data)
    return float(np.hypot(*(data.xpos[body, :2] - start[:2])))


@pytest.mark.parametrize("angle_deg", [0.0, 30.0, 45.0, 90.0])
def test_a_force_on_the_friction_constraint_boundary_sticks(
    purple: Robot, angle_deg: float
) -> None:
    mu = purple.config.friction
    a = math.radians(angle_deg)
    direction = np.array([math.cos(a), math.sin(a)])
    # on the boundary |f_x| + |f_y| = mu f_z, a hair inside so that MuJoCo's cone holds it
    ratio = 0.98 * mu * direction / np.abs(direction).sum()
    # MuJoCo's soft contact creeps under any tangential load (0.3 mm in 0.3 s at half the
    # cone, 2 mm at its boundary); past the cone the sole slides by centimetres
    assert _slide_m(purple, ratio) < 2.5e-3


def test_the_old_pyramid_corner_slides(purple: Robot) -> None:
    mu = purple.config.friction
    assert _slide_m(purple, np.array([mu, mu])) > 0.05  # |f_xy| = 1.41 mu f_z
    assert _slide_m(purple, np.array([1.1 * mu, 0.0])) > 0.02  # just past the cone
