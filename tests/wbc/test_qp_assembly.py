"""The in-place QP assembly against a straightforward reference assembly.

The reference builds every block on its own, as the equations read: one cost term per task
(``Task.add_cost``), the constraint objects' ``(A, b)`` / ``(C, l, u)``, corner Jacobians
from explicit skew matrices, and stacks them with ``np.vstack``. At seeded random states and
every contact set, the optimised QP must hold the same matrices (to rounding) and give the
same solution (to solver tolerance).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from random_states import random_state

from armswing.robot.actuator import ActuatorModel
from armswing.robot.info import BASE_NV
from armswing.robot.robot import Robot
from armswing.wbc import (
    FlightController,
    JumpingController,
    PhaseController,
    RobotState,
    StandingController,
)
from armswing.wbc.config import JointHoldConfig
from armswing.wbc.constraints import INFINITY
from armswing.wbc.contacts import ContactGeometry, ContactSet
from armswing.wbc.qp import WholeBodyQp
from armswing.wbc.solvers import DaqpSolver
from armswing.wbc.tasks import Task

CONTACT_SETS: list[ContactSet] = [(True, True), (True, False), (False, True), (False, False)]
N_STATES = 3


def _reference_corner_jacobian(robot: Robot, state: RobotState, contacts: ContactSet) -> np.ndarray:
    """J_s: for each corner c of each foot in contact, ``J_lin - [R c]x J_ang``, (3 n_forces, nv)."""
    blocks = []
    for k, in_contact in enumerate(contacts):
        if not in_contact:
            continue
        fid = robot.foot_frame_ids[k]
        J = state.frame_jacobian_in_world(fid)
        R = state.frame_placement_in_world(fid).rotation
        for corner in robot.config.corners_in_foot_m:
            r = R @ corner
            skew = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
            blocks.append(J[:3] - skew @ J[3:])
    return np.vstack(blocks) if blocks else np.zeros((0, robot.nv))


def _reference_qp(
    qp: WholeBodyQp,
    state: RobotState,
    tasks: list[Task],
    contacts: ContactSet,
    arm_swing: bool = True,
) -> dict[str, np.ndarray]:
    """The QP of one tick, each block built on its own and stacked."""
    robot, cfg = qp.robot, qp.config
    nv = robot.nv
    contact = ContactGeometry(robot, state, contacts)
    J_s = _reference_corner_jacobian(robot, state, contacts)
    np.testing.assert_allclose(contact.corner_jacobian, J_s, rtol=0, atol=1e-12)
    nf = J_s.shape[0]
    n = nv + nf
    H = np.zeros((n, n))
    g = np.zeros(n)
    for task in tasks:
        task.add_cost(state, H[:nv, :nv], g[:nv])
    H[:nv, :nv] += cfg.acceleration_regularisation * np.eye(nv)
    H[nv:, nv:] += cfg.force_regularisation * np.eye(nf)
    M, h = state.mass_matrix, state.nonlinear_effects
    A_dyn = np.hstack((M[:BASE_NV], -J_s[:, :BASE_NV].T))
    b_dyn = -h[:BASE_NV]
    feet = [k for k, c in enumerate(contacts) if c]
    J_feet = [state.frame_jacobian_in_world(robot.foot_frame_ids[k]) for k in feet]
    A_con = np.hstack((np.vstack(J_feet), np.zeros((6 * len(feet), nf)))) if feet else None
    drift = [state.frame_drift_in_world(robot.foot_frame_ids[k]) for k in feet]
    vel = [state.frame_velocity_in_world(robot.foot_frame_ids[k]) for k in feet]
    k_damp = cfg.contact.velocity_damping_1_s
    b_con = -np.concatenate(drift) - k_damp * np.concatenate(vel) if feet else np.zeros(0)
    C_tau = np.hstack((M[BASE_NV:], -J_s[:, BASE_NV:].T))
    tau_lo, tau_hi = ActuatorModel(robot.limits).torque_bounds_nm(state.joint_velocities_rad_s)
    H += cfg.torque_regularisation * (C_tau.T @ C_tau)
    g += cfg.torque_regularisation * (C_tau.T @ h[BASE_NV:])
    # friction (eq. 10) from the robot config: +-f_x +- f_y <= mu f_z per corner
    mu = robot.config.friction
    C_fr = np.zeros((4 * (nf // 3), n))
    for i in range(nf // 3):
        for j, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
            C_fr[4 * i + j, nv + 3 * i : nv + 3 * i + 3] = (sx, sy, -mu)
    l_fr, u_fr = np.full(4 * (nf // 3), -INFINITY), np.zeros(4 * (nf // 3))
    q_j, v_j = state.joint_positions_rad, state.joint_velocities_rad_s
    hz, a_max = qp.joint_limits.config.horizon_s, qp.joint_limits.config.max_acceleration_rad_s2
    qdd_hi = np.clip(2 * (robot.position_upper_rad - q_j - v_j * hz) / hz**2, -a_max, a_max)
    qdd_lo = np.clip(2 * (robot.position_lower_rad - q_j - v_j * hz) / hz**2, -a_max, a_max)
    if not arm_swing:  # NAS: the arms' qdd fixed to the hold law, from the robot config
        hold = JointHoldConfig()
        arms = [robot.joint_names.index(j) for j in robot.config.arm_joints]
        q0 = robot.posture("standing")[7:]
        law = hold.kp_1_s2 * (q0[arms] - q_j[arms]) - hold.kd_1_s * v_j[arms]
        qdd_lo, qdd_hi = np.minimum(qdd_lo, qdd_hi), qdd_hi
        qdd_lo[arms] = law
        qdd_hi[arms] = law
    f_lo = np.tile([-INFINITY, -INFINITY, 0.0], nf // 3)
    f_hi = np.tile([INFINITY, INFINITY, cfg.contact.max_normal_force_n], nf // 3)
    return {
        "H": H,
        "g": g,
        "A": np.vstack((A_dyn, A_con)) if A_con is not None else A_dyn,
        "b": np.concatenate((b_dyn, b_con)),
        "C": np.vstack((C_tau, C_fr)),
        "lower": np.concatenate((tau_lo - h[BASE_NV:], l_fr)),
        "upper": np.concatenate((tau_hi - h[BASE_NV:], u_fr)),
        "x_lower": np.concatenate((np.full(BASE_NV, -INFINITY), np.minimum(qdd_lo, qdd_hi), f_lo)),
        "x_upper": np.concatenate((np.full(BASE_NV, INFINITY), qdd_hi, f_hi)),
    }


def _controllers(robot: Robot) -> list[PhaseController]:
    return [
        StandingController(robot),
        JumpingController(robot, arm_swing=False),
        FlightController(robot),
    ]


@pytest.mark.parametrize("contacts", CONTACT_SETS)
def test_in_place_qp_matches_reference_assembly(purple: Robot, contacts: ContactSet) -> None:
    rng = np.random.default_rng(sum(2**i for i, c in enumerate(contacts) if c))
    for controller in _controllers(purple):
        for _ in range(N_STATES):
            state = random_state(purple, rng)
            controller.hold_references(state)
            reference = _reference_qp(
                controller.qp, state, controller.tasks, contacts, controller.arm_swing
            )
            for in_place in (True, False):
                problem = controller.qp.build(state, controller.tasks, contacts, in_place=in_place)
                for key, expected in reference.items():
                    scale = max(1.0, float(np.abs(expected).max(initial=0.0)))
                    np.testing.assert_allclose(
                        getattr(problem, key), expected, rtol=0, atol=1e-12 * scale, err_msg=key
                    )
            # Same solution as daqp on the stacked reference blocks, torques from eq. (5).
            result, solution = controller.qp.solve(problem, cold=True)
            assert solution is not None, result.status
            r = reference
            expected = DaqpSolver().solve(
                r["H"],
                r["g"],
                r["A"],
                r["b"],
                r["C"],
                r["lower"],
                r["upper"],
                r["x_lower"],
                r["x_upper"],
            )
            assert expected.x is not None
            nv = purple.nv
            np.testing.assert_allclose(solution.qdd, expected.x[:nv], rtol=0, atol=1e-6)
            np.testing.assert_allclose(
                solution.forces_in_world_n.ravel(), expected.x[nv:], rtol=0, atol=1e-6
            )
            tau = (
                state.mass_matrix[BASE_NV:] @ expected.x[:nv]
                + state.nonlinear_effects[BASE_NV:]
                - problem.contact.corner_jacobian[:, BASE_NV:].T @ expected.x[nv:]
            )
            np.testing.assert_allclose(solution.torques_nm, tau, rtol=0, atol=1e-6)


def test_out_of_place_build_owns_its_arrays(purple: Robot) -> None:
    controller = StandingController(purple)
    rng = np.random.default_rng(7)
    first_state = random_state(purple, rng)
    controller.hold_references(first_state)
    first = controller.qp.build(first_state, controller.tasks, (True, True))
    H, b = first.H.copy(), first.b.copy()
    controller.qp.build(random_state(purple, rng), controller.tasks, (True, True), in_place=True)
    np.testing.assert_array_equal(first.H, H)
    np.testing.assert_array_equal(first.b, b)


def test_one_pass_state_update_equals_the_separate_algorithms(purple: Robot) -> None:
    rng = np.random.default_rng(8)
    model = purple.model
    data = model.createData()
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for _ in range(5):
        state = random_state(purple, rng)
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
