"""A constraint defined here, in this file alone, binds in the QP's solution.

The toy constraints act on one joint's acceleration: ``-a_max <= qdd_j <= a_max`` (an
inequality, one row: the unit row of ``qdd_j`` on ``x = [qdd, F]``) and ``qdd_j = a_0``
(an equality). Their kernels and classes below are all it takes (nothing in ``src/``
names them); the QP must then solve the problem with exactly this row added, written here
a second time with NumPy, and the row must bind: the joint's acceleration without it is
beyond the bound, with it on the bound. Both solvers' paths are checked: the compiled tick
(``solve_tick``, equalities eliminated) and the full QP (``build`` then ``solve``).
"""

from __future__ import annotations

import numba
import numpy as np
import pytest
from random_states import random_state

from armswing.robot.info import BASE_NV
from armswing.robot.robot import Robot
from armswing.wbc import RobotState, StandingController
from armswing.wbc.constraints import (
    CONSTRAINT_KERNELS,
    Constraint,
    ConstraintKinematics,
    ConstraintRows,
)
from armswing.wbc.contacts import ContactSet
from armswing.wbc.solvers import DaqpSolver

JOINT, BOUND = 0, 1  # the toy constraints' parameter row: [joint index, a_max or a_0]
CONTACTS = (True, True)


@numba.njit(cache=False)
def joint_acceleration_bound_rows(
    kin: ConstraintKinematics, p: np.ndarray, out: ConstraintRows
) -> None:
    j = BASE_NV + int(p[JOINT])
    out.rows[0, j] = 1.0
    out.lower[0] = -p[BOUND]
    out.upper[0] = p[BOUND]


@numba.njit(cache=False)
def joint_acceleration_value_rows(
    kin: ConstraintKinematics, p: np.ndarray, out: ConstraintRows
) -> None:
    out.rows[0, BASE_NV + int(p[JOINT])] = 1.0
    out.lower[0] = p[BOUND]


class JointAccelerationBound(Constraint):
    name = "toy_joint_bound"
    kind = "inequality"
    kernel = joint_acceleration_bound_rows

    def __init__(self, joint: int, bound_rad_s2: float) -> None:
        super().__init__(np.array([joint, bound_rad_s2], dtype=float))

    def dim(self, robot: Robot, contacts: ContactSet) -> int:
        return 1


class JointAccelerationValue(Constraint):
    name = "toy_joint_value"
    kind = "equality"
    kernel = joint_acceleration_value_rows

    def __init__(self, joint: int, value_rad_s2: float) -> None:
        super().__init__(np.array([joint, value_rad_s2], dtype=float))

    def dim(self, robot: Robot, contacts: ContactSet) -> int:
        return 1


def _unit_row(robot: Robot, joint: int) -> np.ndarray:
    """The row of ``qdd_j`` on ``x = [qdd, F]`` with both feet down, written from the robot."""
    n_forces = 2 * robot.config.corners_in_foot_m.shape[0]
    row = np.zeros(robot.nv + 3 * n_forces)
    row[BASE_NV + joint] = 1.0
    return row


def _by_hand(
    controller: StandingController,
    state: RobotState,
    row: np.ndarray,
    lower: float,
    upper: float,
    equality: bool,
) -> np.ndarray:
    """x of the QP without the toy constraint plus ``row`` added with NumPy (daqp, full)."""
    p = controller.qp.build(state, controller.tasks, CONTACTS)
    A, b, C, lo, hi = p.A, p.b, p.C, p.lower, p.upper
    if equality:
        A, b = np.vstack((A, row)), np.append(b, lower)
    else:
        C, lo, hi = np.vstack((C, row)), np.append(lo, lower), np.append(hi, upper)
    full = DaqpSolver(eliminate_equalities=False).solve(
        p.H, p.g, A, b, C, lo, hi, p.x_lower, p.x_upper
    )
    assert full.x is not None, full.status
    return full.x


@pytest.mark.parametrize("equality", [False, True], ids=["bound", "value"])
def test_a_constraint_defined_in_a_test_binds_in_the_qp(purple: Robot, equality: bool) -> None:
    kernel = joint_acceleration_value_rows if equality else joint_acceleration_bound_rows
    assert kernel in CONSTRAINT_KERNELS  # the class registered its kernel, nothing else did
    rng = np.random.default_rng(43)
    plain, toy = StandingController(purple), StandingController(purple)
    nv = purple.nv
    for _ in range(3):
        state = random_state(purple, rng)
        for c in (plain, toy):
            c.hold_references(state)
        _, free = plain.qp.solve_tick(state, plain.tasks, CONTACTS)
        assert free is not None
        joint = int(np.argmax(np.abs(free.qdd[BASE_NV:])))
        a_free = float(free.qdd[BASE_NV + joint])
        # Half the unconstrained acceleration: the bound is beyond reach without the row.
        a_max = 0.5 * abs(a_free)
        target = -0.5 * a_free  # the equality: the opposite way, half as fast
        constraint: Constraint = (
            JointAccelerationValue(joint, target)
            if equality
            else JointAccelerationBound(joint, a_max)
        )
        toy.qp.constraints[1:] = []
        toy.qp.add_constraint(constraint)
        # Its Python rows are the unit row of qdd_j, as written here from the robot.
        C, lower, upper = constraint.rows(state, CONTACTS)
        row = _unit_row(purple, joint)
        np.testing.assert_array_equal(C, row[None, :])
        expected = (target, target) if equality else (-a_max, a_max)
        np.testing.assert_array_equal(np.append(lower, upper), expected)
        x = _by_hand(toy, state, row, *expected, equality)
        scale = max(1.0, float(np.abs(x).max()))
        # The compiled tick and the full QP both solve the problem with the row added.
        _, tick = toy.qp.solve_tick(state, toy.tasks, CONTACTS)
        _, full = toy.qp.solve(toy.qp.build(state, toy.tasks, CONTACTS))
        for solution in (tick, full):
            assert solution is not None
            np.testing.assert_allclose(solution.qdd, x[:nv], rtol=0, atol=1e-6 * scale)
            # ... and the row binds: qdd_j on the bound (or at its value), not where it was.
            bound = target if equality else np.sign(a_free) * a_max
            assert abs(solution.qdd[BASE_NV + joint] - bound) < 1e-6 * scale
            assert abs(solution.qdd[BASE_NV + joint] - a_free) > 0.25 * abs(a_free)
        # Its residual is reported by name, and is 0 for the QP's solution.
        problem = toy.qp.build(state, toy.tasks, CONTACTS)
        assert full is not None
        residuals = toy.qp.residuals(problem, full)
        assert residuals[constraint.name] < 1e-6 * scale


def test_a_constraint_needs_a_kind_and_a_kernel() -> None:
    with pytest.raises(TypeError, match="'equality' or an 'inequality'"):

        class Sideways(Constraint):  # refused when the class is made
            kind = "sideways"  # type: ignore[assignment]

    class NoKernel(Constraint):
        def dim(self, robot: Robot, contacts: ContactSet) -> int:
            return 0

    with pytest.raises(TypeError, match="NoKernel names no kernel"):
        NoKernel(np.zeros(0))
