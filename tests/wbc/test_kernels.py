"""The compiled tick against the Python reference: tasks, equality elimination, whole QP.

The controller solves each tick through :func:`armswing.wbc.kernels.tick_qp` (tasks
evaluated in compiled code, equalities removed by variable reduction, daqp on the reduced
problem). These tests check each step against the plain formulation: the tasks' own
``jacobian``/``drift``/``commanded_acceleration``, ``pinocchio.log3``, and daqp on the full
QP with its equality rows.
"""

from __future__ import annotations

import daqp
import numpy as np
import pinocchio as pin
import pytest
from random_states import random_state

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
    kernels,
)
from armswing.wbc.config import TaskGains, WbcConfig
from armswing.wbc.constraints import BASE_DOF, INFINITY
from armswing.wbc.contacts import ContactSet
from armswing.wbc.qp import TaskTable
from armswing.wbc.solvers import ACTIVE_SET_HELD, UNCONSTRAINED, DaqpSolver
from armswing.wbc.tasks import ComTask, FootTask, PostureTask, Task
from armswing.wbc.tasks import base as task_base
from armswing.wbc.tasks.frame import OrientationTask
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


def test_kernel_task_kinds_are_the_task_classes_kinds() -> None:
    assert (
        kernels._COM,
        kernels._CENTROIDAL_ROW,
        kernels._FRAME_POINT,
        kernels._FRAME_ORIENTATION,
        kernels._JOINTS,
    ) == (
        task_base.KERNEL_COM,
        task_base.KERNEL_CENTROIDAL_ROW,
        task_base.KERNEL_FRAME_POINT,
        task_base.KERNEL_FRAME_ORIENTATION,
        task_base.KERNEL_JOINTS,
    )


@pytest.mark.parametrize("angle", [0.0, 1e-9, 1e-5, 1e-3, 0.3, 1.5, 2.1, 3.0, np.pi - 1e-6, np.pi])
def test_log3_matches_pinocchio(angle: float) -> None:
    rng = np.random.default_rng(int(angle * 1e6) % 2**32)
    out = np.empty(3)
    for _ in range(50):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        R = pin.exp3(angle * axis)
        kernels.log3(R, out)
        expected = np.asarray(pin.log3(R))
        if angle < np.pi - 1e-3:
            np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12)
        # At pi the sign of the axis is arbitrary; both give R back.
        np.testing.assert_allclose(pin.exp3(out), R, rtol=0, atol=1e-12)
        assert abs(np.linalg.norm(out) - angle) < 1e-12


def test_frame_kinematics_match_pinocchio(purple: Robot) -> None:
    """Frame Jacobians and drifts from the joint Jacobians equal Pinocchio's frame functions."""
    rng = np.random.default_rng(5)
    frames = [*purple.foot_frame_ids, purple.torso_frame_id]
    frames += [
        f for f in range(purple.model.nframes) if purple.model.frames[f].name.endswith("forearm")
    ]
    supports = np.array([purple.frame_support_mask(f) for f in frames])
    placements = np.zeros((len(frames), 4, 4))
    for _ in range(5):
        state = random_state(purple, rng, tilt=0.1)
        state.fill_placements(frames, placements)
        jacobians, drifts = kernels.frame_kinematics(
            state.joint_jacobians_in_world,
            state.joint_jacobians_time_variation,
            state.v,
            supports,
            placements,
        )
        for i, fid in enumerate(frames):
            np.testing.assert_allclose(
                placements[i], state.frame_placement_in_world(fid).homogeneous, atol=1e-15
            )
            np.testing.assert_allclose(
                jacobians[i], state.frame_jacobian_in_world(fid), rtol=0, atol=1e-12
            )
            np.testing.assert_allclose(drifts[i], state.frame_drift_in_world(fid), atol=1e-11)


def test_compiled_tasks_match_their_python_form(purple: Robot) -> None:
    """Every row of the compiled cost equals the task's own J and ``Jdot v - a_c``."""
    rng = np.random.default_rng(11)
    for controller in _controllers(purple):
        for contacts in CONTACT_SETS:
            state = random_state(purple, rng, tilt=0.1)
            controller.hold_references(state)
            table = TaskTable(purple, controller.tasks, contacts)
            for task in table.compiled:  # references off their hold values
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
                    p[3:] += rng.normal(scale=0.1, size=p.shape[0] - 3)
            state.fill_placements(table.frame_ids, table.placements)
            jacobians, drifts = kernels.frame_kinematics(
                state.joint_jacobians_in_world,
                state.joint_jacobians_time_variation,
                state.v,
                table.supports,
                table.placements,
            )
            n = purple.nv + 3 * purple.config.corners_in_foot_m.shape[0] * sum(contacts)
            J, r, sqrt_w, diagonal, gradient = kernels.evaluate_tasks(
                table.meta,
                table.parameters,
                jacobians,
                drifts,
                table.placements,
                state.centroidal_momentum_matrix,
                state.centroidal_momentum_matrix_derivative,
                state.com_position_in_world_m,
                table.inverse_mass,
                state.q,
                state.v,
                n,
                controller.config.acceleration_regularisation,
                controller.config.force_regularisation,
            )
            row = 0
            expected_diagonal = np.full(n, controller.config.force_regularisation)
            expected_diagonal[: purple.nv] = controller.config.acceleration_regularisation
            expected_gradient = np.zeros(n)
            for task in table.compiled:
                w = task.gains.weight
                if w == 0.0:  # a task that weighs nothing has no rows (the push-off's bound)
                    continue
                if task.kernel_kind == task_base.KERNEL_JOINTS:
                    idx = task.velocity_indices  # type: ignore[attr-defined]
                    expected_diagonal[idx] += w
                    expected_gradient[idx] -= w * task.commanded_acceleration(state)
                    continue
                d = task.dim
                np.testing.assert_allclose(J[row : row + d], task.jacobian(state), atol=1e-12)
                np.testing.assert_allclose(
                    r[row : row + d],
                    task.drift(state) - task.commanded_acceleration(state),
                    rtol=1e-12,
                    atol=1e-9,
                    err_msg=task.name,
                )
                np.testing.assert_allclose(sqrt_w[row : row + d], np.sqrt(w))
                row += d
            assert row == J.shape[0]
            np.testing.assert_allclose(diagonal, expected_diagonal, rtol=1e-14)
            np.testing.assert_allclose(gradient, expected_gradient, rtol=1e-12, atol=1e-9)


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
            tau = p.C[: purple.nu] @ full.x + state.nonlinear_effects[BASE_DOF:]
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


def test_a_task_bound_into_a_new_table_leaves_the_old_one_invalid(purple: Robot) -> None:
    task: Task = FootTask(TaskGains(weight=1.0, kp=10.0, kd=1.0), purple.foot_frame_ids[0])
    first = TaskTable(purple, [task], (False, False))
    assert first.bound()
    second = TaskTable(purple, [task], (True, False))
    assert second.bound() and not first.bound()
    task.set_reference(np.array([0.1, 0.2, -0.7]))
    np.testing.assert_array_equal(second.parameters[0, 3:6], [0.1, 0.2, -0.7])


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
        code = kernels.active_set_solution(H, g, rows, upper, lower, 1e-9, active, sides, y)
        assert code == (2 if active.size else 1)
        np.testing.assert_allclose(y, x, atol=1e-8)
        if active.size:
            code = kernels.active_set_solution(H, g, rows, upper, lower, 1e-9, active, -sides, y)
            assert code != 2
            if code == 1:
                np.testing.assert_allclose(y, x, atol=1e-8)


class _PythonComTask(ComTask):
    """The CoM task evaluated in Python (a task the kernels do not know)."""

    kernel_kind = task_base.KERNEL_PYTHON


class _OwnCostPosture(PostureTask):
    """A task that adds its cost itself: the tick then takes the full-QP path."""

    def add_cost(self, state: RobotState, hessian: np.ndarray, gradient: np.ndarray) -> None:
        Task.add_cost(self, state, hessian, gradient)


@pytest.mark.parametrize("extra", ["python_rows", "own_cost"])
def test_tasks_outside_the_kernels_give_the_same_qp_solution(purple: Robot, extra: str) -> None:
    """A task evaluated in Python joins the compiled tick as extra rows; one with its own
    add_cost sends the tick through build and solve; either way daqp's full-QP solution."""
    rng = np.random.default_rng(31 if extra == "python_rows" else 32)
    controller = StandingController(purple)
    if extra == "python_rows":
        task: Task = _PythonComTask(TaskGains(weight=50.0, kp=100.0, kd=20.0))
    else:
        task = _OwnCostPosture(TaskGains(weight=0.5, kp=30.0, kd=10.0), purple.nv)
    controller.tasks.append(task)
    table = controller.qp.task_table(controller.tasks, (True, True))
    if extra == "python_rows":
        assert table.python_tasks == [task] and not table.custom
    else:  # a posture task with its own add_cost is not the kernels' joint task
        assert task_base.kernel_kind_of(task) == task_base.KERNEL_PYTHON and table.custom
    for _ in range(3):
        state = random_state(purple, rng)
        controller.hold_references(state)
        task.set_reference(  # type: ignore[attr-defined]
            state.com_position_in_world_m + 0.01 if extra == "python_rows" else state.q[7:]
        )
        result, solution = controller.qp.solve_tick(state, controller.tasks, (True, True))
        assert solution is not None, result.status
        p = controller.qp.build(state, controller.tasks, (True, True))
        full = DaqpSolver(eliminate_equalities=False).solve(
            p.H, p.g, p.A, p.b, p.C, p.lower, p.upper, p.x_lower, p.x_upper
        )
        assert full.x is not None
        scale = max(1.0, float(np.abs(full.x).max()))
        np.testing.assert_allclose(solution.qdd, full.x[: purple.nv], atol=1e-6 * scale)
