"""The sagittal merged model against Pinocchio at random symmetric sagittal states.

With ``S(q)`` the map from planar to 3D velocities (left = right, frozen joints 0, the base
twist in the base frame), the planar model must satisfy, to 1e-8:
``M = S^T M_3d S``, ``h = S^T rnea(q, S v, dS/dt v)`` (the 3D acceleration of a planar
motion is ``S a + dS/dt v``), CoM x/z = ``pin.centerOfMass``, the toe and heel point
Jacobians = the x/z rows of Pinocchio's point Jacobians times ``S``, and the centroidal
momentum x/z/pitch = ``pin.computeCentroidalMomentum``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from armswing.robot.config import ROBOTS_DIR
from armswing.robot.robot import load_robot
from armswing.wholebody.model import SagittalModel

ROBOTS = ("purple", "minibiped", "icub", "romeo")
TOL = 1e-8


@pytest.fixture(scope="module", params=ROBOTS)
def model(request: pytest.FixtureRequest) -> SagittalModel:
    name = request.param
    return SagittalModel(load_robot(ROBOTS_DIR / name / f"{name}.toml"))


def _states(model: SagittalModel, n: int = 4) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(7)
    out = []
    for _ in range(n):
        q = model.q_standing + rng.uniform(-0.3, 0.3, model.nq)
        out.append((q, rng.uniform(-3.0, 3.0, model.nq), rng.uniform(-5.0, 5.0, model.nq)))
    return out


def _point_jacobian_xz(robot, data, q3, frame_id: int, corner: np.ndarray) -> np.ndarray:
    """x/z rows (2, nv) of the Jacobian of a point fixed to a frame, in the world."""
    pin.computeJointJacobians(robot.model, data, q3)
    pin.framesForwardKinematics(robot.model, data, q3)
    jac = pin.getFrameJacobian(robot.model, data, frame_id, pin.LOCAL_WORLD_ALIGNED)
    r = data.oMf[frame_id].rotation @ corner
    lin = jac[:3] - pin.skew(r) @ jac[3:]
    return lin[[0, 2]]


def test_left_and_right_are_merged_with_doubled_limits(model: SagittalModel) -> None:
    robot = model.robot
    for joint in model.joints:
        if joint.partner is None:
            continue
        i, k = joint.joint_index, joint.partner_index
        assert joint.peak_torque_nm == pytest.approx(
            robot.limits.torque_nm[i] + robot.limits.torque_nm[k]
        )
    assert model.mass_kg == pytest.approx(robot.mass_kg, rel=1e-12)


def test_mass_matrix_and_bias_match_pinocchio(model: SagittalModel) -> None:
    robot = model.robot
    data = robot.model.createData()
    for q, v, a in _states(model):
        q3 = model.to_3d(q)
        s_map = model.velocity_map(q)
        m3 = pin.crba(robot.model, data, q3)
        m3 = np.triu(m3) + np.triu(m3, 1).T
        np.testing.assert_allclose(model.mass_matrix(q), s_map.T @ m3 @ s_map, atol=TOL)
        drift = model.velocity_map_rate(q, v)
        h3 = pin.rnea(robot.model, data, q3, s_map @ v, drift)
        np.testing.assert_allclose(model.bias(q, v), s_map.T @ h3, atol=TOL)
        tau3 = pin.rnea(robot.model, data, q3, s_map @ v, s_map @ a + drift)
        tau = np.array(model.inverse_dynamics(q, v, a)).ravel()
        np.testing.assert_allclose(tau, s_map.T @ tau3, atol=TOL)
        # At zero velocity the bias is gravity alone: Pinocchio's nonLinearEffects.
        g3 = pin.nonLinearEffects(robot.model, data, q3, np.zeros(robot.nv))
        np.testing.assert_allclose(model.bias(q, 0 * v), s_map.T @ g3, atol=TOL)


def test_com_feet_and_centroidal_momentum_match_pinocchio(model: SagittalModel) -> None:
    robot = model.robot
    data = robot.model.createData()
    corners = np.asarray(robot.config.corners_in_foot_m, dtype=float)
    toe, heel = corners[np.argmax(corners[:, 0])], corners[np.argmin(corners[:, 0])]
    for q, v, _a in _states(model):
        q3 = model.to_3d(q)
        s_map = model.velocity_map(q)
        com3 = pin.centerOfMass(robot.model, data, q3)
        np.testing.assert_allclose(np.array(model.com_fn(q)).ravel(), com3[[0, 2]], atol=TOL)
        for fid in robot.foot_frame_ids:  # both soles: the merged foot is either one
            for corner, pos_fn, jac_fn in (
                (toe, model.toe_fn, model.toe_jacobian_fn),
                (heel, model.heel_fn, model.heel_jacobian_fn),
            ):
                pin.framesForwardKinematics(robot.model, data, q3)
                p3 = data.oMf[fid].act(corner)
                np.testing.assert_allclose(np.array(pos_fn(q)).ravel(), p3[[0, 2]], atol=TOL)
                j3 = _point_jacobian_xz(robot, data, q3, fid, corner)
                np.testing.assert_allclose(np.array(jac_fn(q)), j3 @ s_map, atol=TOL)
        hg = pin.computeCentroidalMomentum(robot.model, data, q3, s_map @ v)
        want = np.array([hg.linear[0], hg.linear[2], hg.angular[1]])
        np.testing.assert_allclose(np.array(model.centroidal_fn(q, v)).ravel(), want, atol=TOL)


def test_the_merged_state_is_symmetric_and_planar(model: SagittalModel) -> None:
    """Every 3D body of a planar state moves in the sagittal plane: no y velocity, no roll or
    yaw rate (so the 3D model's other rows carry nothing the planar one drops)."""
    robot = model.robot
    data = robot.model.createData()
    q, v, _a = _states(model, 1)[0]
    q3 = model.to_3d(q)
    pin.forwardKinematics(robot.model, data, q3, model.velocity_map(q) @ v)
    for j in range(1, robot.model.njoints):
        twist = pin.getVelocity(robot.model, data, j, pin.LOCAL_WORLD_ALIGNED)
        assert abs(twist.linear[1]) < TOL and np.abs(twist.angular[[0, 2]]).max() < TOL


def test_the_torso_frame_pitch_matches_pinocchio(model: SagittalModel) -> None:
    """The pitch the plan bounds is the pitch of the frame the push-off controller bounds
    (``TorsoPitchBoundTask.pitch_rad`` of the torso frame), for a torso on the base (Purple,
    the minibiped) and above a trunk joint (iCub's chest, Romeo's)."""
    import casadi as ca

    from armswing.wbc.tasks.frame import TorsoPitchBoundTask

    robot = model.robot
    data = robot.model.createData()
    q_sym = ca.SX.sym("q", model.nq)
    pitch_fn = ca.Function("pitch", [q_sym], [model.torso_pitch_rad(q_sym)])
    for q, _, _ in _states(model):
        pin.framesForwardKinematics(robot.model, data, model.to_3d(q))
        expected = TorsoPitchBoundTask.pitch_rad(data.oMf[robot.torso_frame_id].rotation)
        assert float(pitch_fn(q)) == pytest.approx(expected, abs=TOL)
