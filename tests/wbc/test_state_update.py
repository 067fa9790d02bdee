"""RobotState's one-pass update (``computeAllTerms``) gives what the separate algorithms give."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from armswing.robot.robot import Robot
from armswing.wbc import RobotState


def _random_state(robot: Robot, rng: np.random.Generator) -> RobotState:
    q = robot.posture("crouch" if rng.random() < 0.5 else "standing").copy()
    q[:3] += rng.normal(scale=0.05, size=3)
    quat = np.array([0.0, 0.0, 0.0, 1.0]) + rng.normal(scale=0.05, size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    q[7:] += rng.normal(scale=0.1, size=robot.nu)
    return RobotState(robot, q, rng.normal(scale=0.5, size=robot.nv))


def test_one_pass_state_update_equals_the_separate_algorithms(purple: Robot) -> None:
    rng = np.random.default_rng(8)
    model = purple.model
    data = model.createData()
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for _ in range(5):
        state = _random_state(purple, rng)
        q, v = state.q, state.v
        pin.dccrba(model, data, q, v)
        np.testing.assert_allclose(state.centroidal_momentum_matrix, data.Ag, atol=1e-12)
        np.testing.assert_allclose(state.centroidal_drift, data.dAg @ v, atol=1e-10)
        np.testing.assert_allclose(state.com_position_in_world_m, data.com[0], atol=1e-12)
        np.testing.assert_allclose(state.mass_matrix, pin.crba(model, data, q), atol=1e-12)
        np.testing.assert_allclose(
            state.nonlinear_effects, pin.nonLinearEffects(model, data, q, v), atol=1e-10
        )
        pin.forwardKinematics(model, data, q, v, np.zeros(purple.nv))
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for fid in (*purple.foot_frame_ids, purple.torso_frame_id):
            np.testing.assert_allclose(
                state.frame_jacobian_in_world(fid),
                pin.getFrameJacobian(model, data, fid, lwa),
                atol=1e-12,
            )
            np.testing.assert_allclose(
                state.frame_drift_in_world(fid),
                pin.getFrameClassicalAcceleration(model, data, fid, lwa).vector,
                atol=1e-10,
            )
