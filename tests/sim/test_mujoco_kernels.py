"""The MuJoCo backend's compiled steps (armswing.sim.mujoco_kernels) against the Python
they replaced: the same bits for the state, MuJoCo's own contact forces, the actuator model."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from armswing.errors import SimulationError
from armswing.robot.mujoco_model import pin_state_from_mujoco
from armswing.robot.robot import Robot
from armswing.sim import MujocoBackend, standing_on_ground
from armswing.sim.mujoco_kernels import command_to_ctrl, pin_state_from_qpos


def _settled(robot: Robot, cone: int | None = None, steps: int = 200) -> MujocoBackend:
    """Purple on the floor, ``steps`` physics steps into a zero-torque drop (its feet down)."""
    sim = MujocoBackend(robot)
    if cone is not None:
        sim.model.opt.cone = cone
        sim._pyramidal = cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    sim.reset(standing_on_ground(robot.posture("standing")))
    for _ in range(steps):
        mujoco.mj_step(sim.model, sim.data)
    return sim


def test_pin_state_is_the_index_maps_bit_for_bit(purple: Robot) -> None:
    """At random MuJoCo states (unnormalised quaternions included), the compiled gather
    gives the (q, v) of pin_state_from_mujoco exactly: Eigen's normalisation and rotation,
    then R^T v in index order."""
    sim = MujocoBackend(purple)
    rng = np.random.default_rng(7)
    for _ in range(300):
        qpos = rng.normal(size=sim.model.nq)
        qvel = rng.normal(scale=3.0, size=sim.model.nv)
        q, v = np.empty(purple.model.nq), np.empty(purple.nv)
        pin_state_from_qpos(qpos, qvel, sim._q_from_qpos, sim._v_from_qvel, q, v)
        q_ref, v_ref = pin_state_from_mujoco(sim.imap, qpos, qvel)
        np.testing.assert_array_equal(q, q_ref)
        np.testing.assert_array_equal(v, v_ref)


def _reference_wrenches(sim: MujocoBackend) -> tuple[np.ndarray, np.ndarray]:
    """Corner contacts and foot wrenches from mj_contactForce, numpy's frame^T f and the
    sole origins from MuJoCo's body poses (the backend's Python before its kernel)."""
    m, d = sim.model, sim.data
    contacts = np.zeros(sim.imap.corner_geom_ids.shape, dtype=bool)
    wrenches = np.zeros((2, 6))
    force6 = np.zeros(6)
    for k in range(d.ncon):
        con = d.contact[k]
        mujoco.mj_contactForce(m, d, k, force6)
        force = con.frame.reshape(3, 3).T @ force6[:3]
        for geom, geom_sign in ((con.geom1, -1.0), (con.geom2, 1.0)):
            hits = np.argwhere(sim.imap.corner_geom_ids == geom)
            if len(hits):
                foot, corner = hits[0]
                sign = geom_sign
                break
        else:
            continue
        body = sim.imap.foot_body_ids[foot]
        origin = d.xpos[body] + d.xmat[body].reshape(3, 3) @ sim._sole_in_body[foot]
        contacts[foot, corner] = True
        wrenches[foot, :3] += sign * force
        wrenches[foot, 3:] += np.cross(con.pos - origin, sign * force)
    return contacts, wrenches


@pytest.mark.parametrize("cone", [mujoco.mjtCone.mjCONE_PYRAMIDAL, mujoco.mjtCone.mjCONE_ELLIPTIC])
def test_sole_wrenches_are_mujocos_contact_forces(purple: Robot, cone: int) -> None:
    """The observed foot forces are mj_contactForce's rotated to world bit for bit (both
    cones) and the torques r x f about the sole origins to rounding (the weight they carry
    standing is tests/sim/test_closed_loop.py's)."""
    sim = _settled(purple, cone)
    obs = sim.observe()
    contacts, wrenches = _reference_wrenches(sim)
    assert sim.data.ncon > 0 and contacts.any()
    np.testing.assert_array_equal(obs.corner_contacts, contacts)
    np.testing.assert_array_equal(obs.foot_wrenches_in_world[:, :3], wrenches[:, :3])
    np.testing.assert_allclose(obs.foot_wrenches_in_world[:, 3:], wrenches[:, 3:], atol=1e-12)
    assert obs.foot_contacts == (bool(contacts[0].any()), bool(contacts[1].any()))
    # The ground pushes the feet up.
    assert (obs.foot_wrenches_in_world[:, 2] >= 0.0).all()
    assert obs.foot_wrenches_in_world[:, 2].sum() > 0.0


def test_command_goes_through_the_actuator_model(purple: Robot) -> None:
    """The command reaches d.ctrl at each joint's actuator as ActuatorModel.apply gives it
    at the joint speeds; a non-finite command writes nothing and the step refuses it."""
    sim = _settled(purple)
    rng = np.random.default_rng(2)
    d = sim.data
    d.qvel[:] = rng.normal(size=sim.model.nv)
    # Joint speeds on both sides of the torque-speed knee, motoring and braking.
    d.qvel[sim.imap.joint_dof_adr] = rng.normal(scale=sim.actuators.no_load_speed_rad_s)
    tau = rng.normal(scale=2.0 * sim.actuators.peak_torque_nm)
    applied = np.zeros(purple.nu)
    ok = command_to_ctrl(
        tau,
        d.qvel,
        sim._joint_dof_adr,
        sim._actuator_ids,
        sim._peak_nm,
        sim._no_load_rad_s,
        sim._slope_span_rad_s,
        True,
        applied,
        d.ctrl,
    )
    expected = sim.actuators.apply(tau, d.qvel[sim.imap.joint_dof_adr])
    assert ok
    np.testing.assert_array_equal(applied, expected)
    np.testing.assert_array_equal(d.ctrl[sim.imap.actuator_ids], expected)
    before = d.ctrl.copy()
    tau[3] = np.nan
    with pytest.raises(SimulationError, match="finite values"):
        sim.step(tau)
    np.testing.assert_array_equal(d.ctrl, before)
