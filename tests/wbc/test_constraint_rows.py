"""The constraint objects' rows and residuals against hand-written values (eqs. 5, 10)."""

from __future__ import annotations

import numpy as np
import pytest
from random_states import random_state

from armswing.robot.robot import Robot
from armswing.wbc.config import ContactConfig
from armswing.wbc.constraints import INFINITY, ContactConstraint, FrictionConstraint
from armswing.wbc.contacts import ContactGeometry


def test_friction_rows_are_the_four_faces_with_the_scaled_coefficient() -> None:
    friction = FrictionConstraint(0.8, ContactConfig(friction_scale=0.5, max_normal_force_n=900.0))
    assert friction.mu == pytest.approx(0.4)
    C, lower, upper = friction.inequality(2, 2)  # nv = 2, two corners
    expected = np.zeros((8, 8))
    for i in range(2):
        for j, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
            expected[4 * i + j, 2 + 3 * i : 5 + 3 * i] = (sx, sy, -0.4)
    np.testing.assert_array_equal(C, expected)
    np.testing.assert_array_equal(lower, -INFINITY)
    np.testing.assert_array_equal(upper, 0.0)
    lo, hi = friction.bounds(2)
    np.testing.assert_array_equal(lo, [-INFINITY, -INFINITY, 0.0] * 2)
    np.testing.assert_array_equal(hi, [INFINITY, INFINITY, 900.0] * 2)
    assert friction.bounds(3)[0].shape == (9,) and friction.bounds(2)[0] is lo  # cached per size


def test_friction_violation_in_newtons() -> None:
    friction = FrictionConstraint(0.5, ContactConfig(max_normal_force_n=100.0))
    assert friction.violation(np.array([3.0, 2.0, 10.0])) == 0.0  # 5 <= 0.5 * 10
    assert friction.violation(np.array([1.0, 1.0, 10.0])) == 0.0  # inside: 0, not negative
    assert friction.violation(np.array([4.0, -3.0, 10.0])) == pytest.approx(2.0)
    assert friction.violation(np.array([0.0, 0.0, -2.0])) == pytest.approx(2.0)  # pulling
    assert friction.violation(np.array([0.0, 0.0, 130.0])) == pytest.approx(30.0)  # too hard
    assert friction.violation(np.array([0.0, 0.0, 5.0, 0.0, 0.0, 120.0])) == pytest.approx(20.0)
    assert friction.violation(np.zeros(0)) == 0.0


def test_contact_residual_with_velocity_damping(purple: Robot) -> None:
    """``J_c qdd + Jdot_c v + k J_c v`` for the feet in contact (eq. 5, second line)."""
    rng = np.random.default_rng(7)
    state = random_state(purple, rng)
    contact = ContactGeometry(purple, state, (True, False))
    k = 12.0
    constraint = ContactConstraint(ContactConfig(velocity_damping_1_s=k))
    qdd = rng.normal(size=purple.nv)
    expected = contact.foot_jacobian @ qdd + contact.foot_drift + k * contact.foot_velocity
    np.testing.assert_allclose(constraint.residual(state, contact, qdd), expected, atol=1e-12)
    A, b = constraint.equality(state, contact)
    assert A.shape == (6, purple.nv + 3 * contact.n_forces)
    np.testing.assert_array_equal(A[:, purple.nv :], 0.0)
    np.testing.assert_allclose(b, -contact.foot_drift - k * contact.foot_velocity, atol=1e-12)
