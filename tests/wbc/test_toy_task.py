"""A task defined here, in this file alone, runs in the compiled tick.

The toy task tracks the CoM's forward coordinate only: one row ``J = A_g[x] / m``, drift
``Adot_g[x] v / m`` and ``a_c = K_P (x_d - x) - K_D xdot``. Its kernel and class below are
all it takes (nothing in ``src/`` names it); the tick must then solve the QP whose cost has
exactly this term added, written here a second time with NumPy from the state.
"""

from __future__ import annotations

import numba
import numpy as np
from random_states import random_state

from armswing.robot.robot import Robot
from armswing.wbc import RobotState, StandingController
from armswing.wbc.config import TaskGains
from armswing.wbc.solvers import DaqpSolver
from armswing.wbc.tasks import Task
from armswing.wbc.tasks.base import KD, KERNELS, KP, REFERENCES, TaskKinematics, TaskRows

TARGET = REFERENCES  # x_d [m] in the toy task's parameter row


@numba.njit(cache=False)
def com_forward_rows(kin: TaskKinematics, p: np.ndarray, frame: int, out: TaskRows) -> None:
    m_inv = kin.inverse_mass_1_kg
    for j in range(kin.v.shape[0]):
        out.jacobian[0, j] = kin.centroidal_momentum_matrix[0, j] * m_inv
    out.drift[0] = kin.centroidal_drift[0] * m_inv
    velocity = kin.centroidal_momentum[0] * m_inv
    out.command[0] = p[KP] * (p[TARGET] - kin.com_position_in_world_m[0]) - p[KD] * velocity


class ComForwardTask(Task):
    name = "com_forward"
    dim = 1
    kernel = com_forward_rows
    parameter_width = TARGET + 1

    def set_reference(self, forward_m: float) -> None:
        self._parameters[TARGET] = forward_m


def _toy_cost(state: RobotState, task: ComForwardTask) -> tuple[np.ndarray, float]:
    """The toy task's J (nv,) and ``Jdot v - a_c``, from the state with NumPy."""
    m = state.robot.mass_kg
    J = state.centroidal_momentum_matrix[0] / m
    drift = float(state.centroidal_momentum_matrix_derivative[0] @ state.v) / m
    x, xdot = state.com_position_in_world_m[0], float(J @ state.v)
    g = task.gains
    return J, drift - (g.kp * (task.parameters[TARGET] - x) - g.kd * xdot)


def test_a_task_defined_in_a_test_runs_in_the_compiled_tick(purple: Robot) -> None:
    assert com_forward_rows in KERNELS  # the class registered its kernel, nothing else did
    rng = np.random.default_rng(41)
    controller = StandingController(purple)
    toy = ComForwardTask(TaskGains(weight=200.0, kp=80.0, kd=15.0))
    plain = list(controller.tasks)
    controller.tasks.append(toy)
    nv = purple.nv
    for _ in range(3):
        state = random_state(purple, rng)
        controller.hold_references(state)
        toy.set_reference(state.com_position_in_world_m[0] + 0.03)
        result, solution = controller.qp.solve_tick(state, controller.tasks, (True, True))
        assert solution is not None, result.status
        # The QP without the toy task, plus its cost written out here.
        p = controller.qp.build(state, plain, (True, True))
        J, r = _toy_cost(state, toy)
        H, g = p.H.copy(), p.g.copy()
        H[:nv, :nv] += toy.gains.weight * np.outer(J, J)
        g[:nv] += toy.gains.weight * J * r
        full = DaqpSolver(eliminate_equalities=False).solve(
            H, g, p.A, p.b, p.C, p.lower, p.upper, p.x_lower, p.x_upper
        )
        assert full.x is not None, full.status
        scale = max(1.0, float(np.abs(full.x).max()))
        np.testing.assert_allclose(solution.qdd, full.x[:nv], rtol=0, atol=1e-6 * scale)
        # And the toy task acted: the CoM's forward acceleration moved towards its command.
        _, without = controller.qp.solve_tick(state, plain, (True, True))
        assert without is not None
        command = float(J @ solution.qdd) + r  # J qdd + Jdot v - a_c, the task's residual
        assert abs(command) < abs(float(J @ without.qdd) + r)
