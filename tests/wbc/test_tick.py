"""The compiled tick against the plain formulation: the cost, equality elimination, whole QP.

The controller solves each tick with the tasks' kernels composed into the cost
(:mod:`armswing.wbc.tasks.compose`) and the reduced QP of
:func:`armswing.wbc.solvers.reduced_qp.tick_core` (equalities removed by variable
reduction, daqp on the reduced problem). These tests check each step against the plain
formulation: each task's own rows weighted and summed, and daqp on the full QP with its
equality rows.
"""

from __future__ import annotations

import daqp
import numpy as np
import pinocchio as pin
import pytest
from random_states import random_state

from armswing.robot.info import BASE_NV
from armswing.robot.robot import Robot
from armswing.wbc import (
    ControllerProfile,
    FlightController,
    JumpingController,
    LandingController,
    PhaseController,
    PhaseWbc,
    RobotState,
    StandingController,
)
from armswing.wbc.config import TaskGains, WbcConfig
from armswing.wbc.constraints import INFINITY
from armswing.wbc.contacts import ContactSet
from armswing.wbc.qp import TaskTable
from armswing.wbc.solvers import ACTIVE_SET_HELD, UNCONSTRAINED, DaqpSolver
from armswing.wbc.solvers.reduced_qp import active_set_solution
from armswing.wbc.tasks import ComTask, FootTask, Task
from armswing.wbc.tasks.base import REFERENCES
from armswing.wbc.tasks.frame import POSITION, OrientationTask
from armswing.wbc.tasks.posture import JointTask

CONTACT_SETS: list[ContactSet] = [(True, True), (True, False), (False, True), (False, False)]
KERNEL_PATHS = (UNCONSTRAINED, ACTIVE_SET_HELD)


def _controllers(robot: Robot) -> list[PhaseController]:
    return [
        StandingController(robot),
        JumpingController(robot),
        JumpingController(robot, arm_swing=False, config=WbcConfig(torque_regularisation=0.0)),
        JumpingController(robot, profile=ControllerProfile.named("paper")),
        PhaseController(
            robot,
            PhaseWbc(
                "jumping",
                ("com", "pitch_momentum", "posture"),
                WbcConfig(torque_regularisation=0.0),
            ),
        ),
        FlightController(robot),
        LandingController(robot),
    ]


def test_the_composed_cost_is_each_tasks_rows_weighted(purple: Robot) -> None:
    """The tick's cost terms are each task's own rows (its kernel called alone, through the
    Python API), stacked with ``sqrt(w)``, or, for a joint task, ``w J'J`` and
    ``w J'(Jdot v - a_c)`` added to the diagonal and gradient; the weightless have no rows."""
    rng = np.random.default_rng(11)
    for controller in _controllers(purple):
        for contacts in CONTACT_SETS:
            state = random_state(purple, rng, tilt=0.1)
            controller.hold_references(state)
            table = TaskTable(purple, controller.tasks, contacts)
            for task in table.tasks:  # references off their hold values
                if isinstance(task, OrientationTask):
                    task.set_reference(
                        pin.exp3(rng.normal(scale=0.3, size=3)),
                        rng.normal(size=3),
                        rng.normal(size=3),
                    )
                elif isinstance(task, JointTask):
                    task.set_reference(state.joint_positions_rad + rng.normal(size=purple.nu))
                else:
                    p = task.parameters
                    p[REFERENCES:] += rng.normal(scale=0.1, size=p.shape[0] - REFERENCES)
            cfg = controller.config
            k = table.evaluate(state, cfg.acceleration_regularisation, cfg.force_regularisation)
            n = purple.nv + 3 * purple.config.corners_in_foot_m.shape[0] * sum(contacts)
            row = 0
            expected_diagonal = np.full(n, cfg.force_regularisation)
            expected_diagonal[: purple.nv] = cfg.acceleration_regularisation
            expected_gradient = np.zeros(n)
            for task in table.tasks:
                w = task.gains.weight
                if w == 0.0:  # a task that weighs nothing has no rows (the push-off's bound)
                    continue
                J, drift, command = task.rows(state)
                if type(task).diagonal:
                    expected_diagonal[: purple.nv] += w * np.sum(J * J, axis=0)
                    expected_gradient[: purple.nv] += w * J.T @ (drift - command)
                    continue
                d = task.dim
                np.testing.assert_array_equal(table.rows[row : row + d], J, err_msg=task.name)
                np.testing.assert_allclose(
                    table.residual[row : row + d], drift - command, rtol=1e-13, atol=1e-12
                )
                np.testing.assert_allclose(table.sqrt_weight[row : row + d], np.sqrt(w))
                row += d
            assert row == k
            np.testing.assert_allclose(table.diagonal, expected_diagonal, rtol=1e-14)
            np.testing.assert_allclose(table.gradient, expected_gradient, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("contacts", CONTACT_SETS)
def test_compiled_tick_solves_the_full_qp(purple: Robot, contacts: ContactSet) -> None:
    """solve_tick's solution is daqp's on the full QP with its equality rows (build).

    The three ways a tick ends are met: daqp on the reduced QP; the reduced QP's KKT point
    with the last tick's active set, when it holds; and its unconstrained minimizer, when it
    satisfies every constraint.
    """
    rng = np.random.default_rng(sum(2**i for i, c in enumerate(contacts) if c) + 20)
    paths = set()
    for controller in _controllers(purple):
        for scale, cold in ((1.0, True), (1.0, False), (1.0, True), (0.01, True), (0.0, True)):
            # Fast states (constraints active) and near rest; each warm tick is the state
            # just before it moved a little, so that the last active set may still hold.
            if scale == 0.0:  # at rest in the standing posture: no constraint active
                state = RobotState(purple, purple.posture("standing"), np.zeros(purple.nv))
            elif cold:
                state = random_state(purple, rng, tilt=0.1)
                state.update(state.q, scale * state.v)
            else:
                state.update(pin.integrate(purple.model, state.q, 1e-3 * state.v), state.v)
            controller.hold_references(state)
            result, solution = controller.qp.solve_tick(
                state, controller.tasks, contacts, cold=cold
            )
            assert solution is not None, result.status
            paths.add(result.status if result.status in KERNEL_PATHS else "daqp")
            p = controller.qp.build(state, controller.tasks, contacts)
            full = DaqpSolver(eliminate_equalities=False).solve(
                p.H, p.g, p.A, p.b, p.C, p.lower, p.upper, p.x_lower, p.x_upper
            )
            assert full.x is not None, full.status
            nv = purple.nv
            scale = max(1.0, float(np.abs(full.x).max()))
            np.testing.assert_allclose(solution.qdd, full.x[:nv], rtol=0, atol=1e-6 * scale)
            np.testing.assert_allclose(
                solution.forces_in_world_n.ravel(), full.x[nv:], rtol=0, atol=1e-6 * scale
            )
            tau = p.C[: purple.nu] @ full.x + state.nonlinear_effects[BASE_NV:]
            np.testing.assert_allclose(solution.torques_nm, tau, rtol=0, atol=1e-6 * scale)
            residuals = controller.qp.residuals(p, solution)
            assert max(residuals.values()) < 1e-6, residuals
    if any(contacts):  # the three ways a tick ends
        assert paths == {"daqp", UNCONSTRAINED, ACTIVE_SET_HELD}, paths


def test_elimination_of_redundant_and_inconsistent_equalities() -> None:
    """A repeated equality row is dropped (residual 0); a contradicting one is reported."""
    rng = np.random.default_rng(3)
    n, m_eq, m_in = 8, 3, 4
    L = rng.normal(size=(n, n))
    H = L @ L.T + np.eye(n)
    g = rng.normal(size=n)
    A = rng.normal(size=(m_eq, n))
    b = rng.normal(size=m_eq)
    C = rng.normal(size=(m_in, n))
    x_lo, x_hi = np.full(n, -INFINITY), np.full(n, INFINITY)
    x_lo[5:], x_hi[5:] = -1.0, 1.0
    lo, hi = np.full(m_in, -INFINITY), np.full(m_in, 0.5)
    reference = DaqpSolver(eliminate_equalities=False).solve(H, g, A, b, C, lo, hi, x_lo, x_hi)
    assert reference.x is not None
    A2, b2 = np.vstack((A, 2.0 * A[1])), np.append(b, 2.0 * b[1])
    reduced = DaqpSolver().solve(H, g, A2, b2, C, lo, hi, x_lo, x_hi)
    assert reduced.x is not None, reduced.status
    np.testing.assert_allclose(reduced.x, reference.x, atol=1e-8)
    np.testing.assert_allclose(A @ reduced.x, b, atol=1e-10)
    bad = DaqpSolver().solve(H, g, A2, np.append(b, 2.0 * b[1] + 1.0), C, lo, hi, x_lo, x_hi)
    assert bad.x is None and "inconsistent" in bad.status


def test_tables_of_the_same_tasks_share_parameters_and_another_list_rebinds(
    purple: Robot,
) -> None:
    task: Task = FootTask(TaskGains(weight=1.0, kp=10.0, kd=1.0), purple.foot_frame_ids[0])
    first = TaskTable(purple, [task], (False, False))
    second = TaskTable(purple, [task], (True, False))  # the same tasks, another contact set
    assert first.bound() and second.bound() and second.parameters is first.parameters
    task.set_reference(np.array([0.1, 0.2, -0.7]))
    np.testing.assert_array_equal(first.parameters[0, POSITION : POSITION + 3], [0.1, 0.2, -0.7])
    com = ComTask(TaskGains(weight=1.0, kp=10.0, kd=1.0))
    third = TaskTable(purple, [com, task], (True, False))  # another list: the task moves
    assert third.bound() and not first.bound() and not second.bound()
    task.set_reference(np.array([0.3, 0.2, -0.7]))
    assert third.parameters[1, POSITION] == 0.3 and first.parameters[0, POSITION] == 0.1


def test_active_set_guess_is_taken_only_when_the_kkt_conditions_hold() -> None:
    """A right guess gives daqp's solution; a wrong one is refused (never a wrong answer)."""
    rng = np.random.default_rng(9)
    n, m = 6, 5
    for _ in range(20):
        L = rng.normal(size=(n, n))
        H = L @ L.T + 0.5 * np.eye(n)
        g = rng.normal(scale=3.0, size=n)
        rows = rng.normal(size=(m, n))
        upper = np.concatenate((np.full(n, 0.5), rng.uniform(0.0, 1.0, m)))
        lower = np.concatenate((np.full(n, -0.5), np.full(m, -INFINITY)))
        x, _, flag, info = daqp.solve(H, g, rows, upper, lower, np.zeros(n + m, np.int32))
        assert flag == 1
        active = np.flatnonzero(info["lam"])
        sides = np.sign(info["lam"][active])
        y = np.empty(n)
        code = active_set_solution(H, g, rows, upper, lower, 1e-9, active, sides, y)
        assert code == (2 if active.size else 1)
        np.testing.assert_allclose(y, x, atol=1e-8)
        if active.size:
            code = active_set_solution(H, g, rows, upper, lower, 1e-9, active, -sides, y)
            assert code != 2
            if code == 1:
                np.testing.assert_allclose(y, x, atol=1e-8)


def test_a_tick_fills_the_feet_in_contact_and_the_frames_of_weighted_tasks(
    purple: Robot,
) -> None:
    """``frame_slots``: the soles in contact and each frame a weighted task reads, filled
    with Pinocchio's quantities; a frame only weightless tasks read keeps its old values."""
    left, right = purple.foot_frame_ids
    swing = FootTask(TaskGains(weight=1.0, kp=10.0, kd=1.0), right)
    torso = OrientationTask(TaskGains(weight=0.0, kp=10.0, kd=1.0), purple.torso_frame_id)
    table = TaskTable(purple, [swing, torso], (True, False))
    assert table.frame_ids == [left, right, purple.torso_frame_id]
    assert table.frame_slots() == [0, 1]
    state = random_state(purple, np.random.default_rng(3), tilt=0.1)
    table.fill_frames(state)
    for slot in (0, 1):
        fid = table.frame_ids[slot]
        np.testing.assert_array_equal(
            table.frame_jacobians[slot], state.frame_jacobian_in_world(fid)
        )
        np.testing.assert_array_equal(table.frame_drifts[slot], state.frame_drift_in_world(fid))
        np.testing.assert_array_equal(
            table.frame_placements[slot], state.frame_placement_in_world(fid).homogeneous
        )
    assert not table.frame_jacobians[2].any()  # weightless: never fetched
    torso.gains = TaskGains(weight=1.0, kp=10.0, kd=1.0)
    swing.gains = TaskGains(weight=0.0, kp=10.0, kd=1.0)
    assert table.frame_slots() == [0, 2]  # a sole in contact is filled whatever the tasks
