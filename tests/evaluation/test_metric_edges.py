"""The metrics at their edges: the shortest logs, bounds met exactly, nan inputs, messages.

Each case has an answer a reader can check by hand; together they pin the comparisons
(``<`` against ``<=``), the handled sizes and the error messages of every metric.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from armswing.errors import ArmswingError
from armswing.evaluation import metrics as m

NAN = math.nan


@pytest.mark.parametrize(
    ("name", "call"),
    [
        ("settling_time_s", lambda t: m.settling_time_s(t, np.zeros(2), 0.1, 0.0, 0.0)),
        ("tlse_integral", lambda t: m.tlse_integral(t, np.zeros(2))),
        ("absolute_joint_work_j", lambda t: m.absolute_joint_work_j(t, np.ones(2), np.ones(2))),
        ("positive_joint_work_j", lambda t: m.positive_joint_work_j(t, np.ones(2), np.ones(2))),
        (
            "time_at_joint_limits_s",
            lambda t: m.time_at_joint_limits_s(t, np.zeros((2, 1)), [-1.0], [1.0], 0.1),
        ),
    ],
)
def test_time_errors_name_the_metric(name: str, call) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ArmswingError) as wrong_shape:
        call(np.array([0.0, 1.0, 2.0]))
    assert str(wrong_shape.value) == (
        f"{name}: time_s has shape (3,); expected (2,), one time per sample"
    )
    with pytest.raises(ArmswingError) as repeated:
        call(np.array([1.0, 1.0]))  # two samples at the same time
    assert str(repeated.value) == f"{name}: time_s must be strictly increasing"


def test_other_input_errors_are_one_line_each() -> None:
    with pytest.raises(ArmswingError, match=r"^settling_time_s: dwell_s must be >= 0, got -1$"):
        m.settling_time_s(np.arange(3.0), np.zeros(3), 0.1, 0.0, -1)
    assert m.settling_time_s(np.arange(3.0), np.zeros(3), 0.1, 0.0, 0.0) == 0.0  # dwell 0 is valid
    with pytest.raises(
        ArmswingError, match=r"^joint_power_w: tau_nm has shape \(2,\) and qd_rad_s \(3,\)"
    ):
        m.joint_power_w(np.ones(2), np.ones(3))
    with pytest.raises(
        ArmswingError, match=r"^limb_power_w: expected \(n, k\) arrays, got shape \(3,\)$"
    ):
        m.limb_power_w(np.ones(3), np.ones(3))
    with pytest.raises(
        ArmswingError,
        match=r"^foot_slip_m: expected \(n, 2\) positions and \(n,\) contacts, got \(2, 2\) and \(3,\)$",
    ):
        m.foot_slip_m(np.zeros((2, 2)), np.ones(3, dtype=bool))
    with pytest.raises(ArmswingError, match=r"^foot_slip_m: .* got \(2, 3\) and \(2,\)$"):
        m.foot_slip_m(np.zeros((2, 3)), np.ones(2, dtype=bool))
    with pytest.raises(
        ArmswingError, match=r"^time_at_joint_limits_s: margin_rad must be >= 0, got -0.1$"
    ):
        m.time_at_joint_limits_s(np.arange(2.0), np.zeros((2, 1)), [-1.0], [1.0], -0.1)
    with pytest.raises(
        ArmswingError, match=r"^stabilization_time_s: no threshold for signal 'vz'$"
    ):
        m.stabilization_time_s(np.arange(2.0), {"vz": np.zeros(2)}, {}, 0.0, 0.0)


def test_agility_is_nan_for_any_missing_input_and_for_no_stance() -> None:
    assert m.hdma_m_per_s(3.0, 4.0, 1.0, 1.5) == 2.0  # sqrt(9 + 16) / 2.5
    for args in (
        (NAN, 4.0, 1.0, 1.5),
        (3.0, NAN, 1.0, 1.5),
        (3.0, 4.0, NAN, 1.5),
        (3.0, 4.0, 1.0, NAN),
    ):
        assert math.isnan(m.hdma_m_per_s(*args)), args
    assert m.vertical_jumping_agility_m_per_s(0.3, 0.5, 0.0) == pytest.approx(0.6)  # no apogee yet
    for args in (
        (NAN, 0.5, 0.1),
        (0.3, NAN, 0.1),
        (0.3, 0.5, NAN),
        (0.3, 0.0, 0.1),
        (0.3, -0.1, 0.1),
    ):
        assert math.isnan(m.vertical_jumping_agility_m_per_s(*args)), args
    assert math.isnan(m.vertical_jumping_agility_m_per_s(0.3, 0.5, -0.1))


def test_one_and_two_sample_logs() -> None:
    assert m.apex_height_m(np.array([0.8]), 0.75) == pytest.approx(0.05)
    assert math.isnan(m.apex_height_m(np.array([]), 0.75))
    # two samples: one interval, the trapezoid of it
    t2 = np.array([0.0, 2.0])
    assert m.tlse_integral(t2, np.array([1.0, 3.0])) == 4.0
    assert m.tlse_integral(np.array([0.0]), np.array([5.0])) == 0.0
    assert float(m.absolute_joint_work_j(t2, np.array([1.0, 3.0]), np.ones(2))) == 4.0
    assert float(m.positive_joint_work_j(t2, np.array([1.0, 3.0]), np.ones(2))) == 4.0
    one = m.absolute_joint_work_j(np.array([0.0]), np.ones((1, 3)), np.ones((1, 3)))
    assert one.shape == (3,) and np.all(one == 0.0)
    at = m.time_at_joint_limits_s(t2, np.array([[1.0], [0.0]]), [-1.0], [1.0], 0.0)
    assert at == 2.0  # at the upper limit over the one interval (margin 0 counts equality)
    assert m.time_at_joint_limits_s(np.array([0.0]), np.ones((1, 1)), [-1.0], [1.0], 0.0) == 0.0


def test_bounds_met_with_equality_count() -> None:
    t = np.array([0.0, 1.0, 3.0])
    q = np.array([[-0.9], [0.0], [0.0]])  # lower + margin exactly, then free
    assert m.time_at_joint_limits_s(t, q, [-1.0], [1.0], 0.1) == 1.0
    mask = np.array([False, True, True])
    assert m.time_at_joint_limits_s(t, q, [-1.0], [1.0], 0.1, mask) == 0.0
    q2 = np.array([[-0.9], [-0.95], [0.0]])  # at the limit over both intervals
    assert m.time_at_joint_limits_s(t, q2, [-1.0], [1.0], 0.1, mask) == 2.0  # the second only
    # a normal force exactly at the threshold is not a loaded foot
    ratio = m.friction_ratio(np.array([[1.0, 0.0, 5.0], [1.0, 0.0, 10.0]]), 5.0)
    assert math.isnan(ratio[0]) and ratio[1] == 0.1


def test_positive_work_honours_the_interval_mask() -> None:
    t = np.array([0.0, 1.0, 2.0])
    work = m.positive_joint_work_j(t, np.full(3, 2.0), np.ones(3), np.array([True, False, True]))
    assert float(work) == 2.0  # only the first interval


def test_steady_states_and_targets_other_than_zero() -> None:
    s = np.array([1.0, 3.0])
    assert m.tlse_sum(s, steady_state=1.0) == 2.0
    assert m.tlse_integral(np.array([0.0, 1.0]), s, steady_state=1.0) == 1.0
    t = np.arange(6.0)
    signal = np.array([5.0, 3.0, 2.05, 1.95, 2.0, 2.0])  # enters 2 +- 0.1 between t = 1 and 2
    entry = 1.0 + (3.0 - 2.1) / (3.0 - 2.05)  # linear interpolation of the band's edge
    assert m.settling_time_s(t, signal, 0.1, 0.0, 3.0, target=2.0) == pytest.approx(entry)
    assert math.isnan(m.settling_time_s(t, signal, 0.1, 0.0, 3.0, target=-2.0))
    # a value exactly on the band's edge is inside it
    assert m.settling_time_s(t, np.array([1.0, 0.1, 0.1, 0.1, 0.1, 0.1]), 0.1, 0.0, 2.0) == 1.0


def test_settling_past_the_plan_and_relative_change() -> None:
    assert m.settling_past_s(2.5, 2.0) == 0.5 and m.settling_past_s(1.5, 2.0) == -0.5
    assert math.isnan(m.settling_past_s(2.5, NAN)) and math.isnan(m.settling_past_s(NAN, 2.0))
    assert m.relative_change(3.0, 2.0) == 0.5 and m.relative_change(1.0, -2.0) == 1.5
    assert math.isnan(m.relative_change(NAN, 2.0)) and math.isnan(m.relative_change(3.0, NAN))
    assert math.isnan(m.relative_change(3.0, 0.0))
    assert math.isnan(m.peak_abs(np.array([NAN, NAN]))) and m.peak_abs(np.array([-3.0, NAN])) == 3.0


def test_foot_slip_at_the_ends_of_the_log() -> None:
    xy = np.array([[0.0, 0.0], [0.0, 0.0], [0.3, 0.4], [1.0, 1.0], [2.0, 2.0]])
    # in contact over samples 0-2 (drifts 0.5 m), then off, then only the last sample
    contact = np.array([True, True, True, False, True])
    assert m.foot_slip_m(xy, contact) == pytest.approx(0.5)
    # a contact run that lasts to the last sample counts that sample
    assert m.foot_slip_m(xy, np.array([False, False, True, True, True])) == pytest.approx(
        math.hypot(1.7, 1.6)
    )
    assert m.foot_slip_m(xy, np.array([False, False, False, True, True])) == pytest.approx(
        math.hypot(1.0, 1.0)
    )
    assert m.foot_slip_m(xy, np.zeros(5, dtype=bool)) == 0.0


def test_settling_after_several_samples_outside_and_a_short_first_visit() -> None:
    t = np.arange(10.0)
    # outside for three samples, inside for one (too short), outside, then inside for good
    signal = np.array([5.0, 4.0, 3.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    entry = 4.0 + (3.0 - 0.1) / 3.0  # interpolated between t = 4 (3.0) and t = 5 (0.0)
    assert m.settling_time_s(t, signal, 0.1, 0.0, 3.0) == pytest.approx(entry)
    # the dwell met exactly counts: inside from t = 5 on, the log ends at t = 9
    assert m.settling_time_s(
        t, np.r_[np.full(5, 5.0), np.zeros(5)], 0.1, 0.0, 9.0 - (4.0 + 4.9 / 5.0)
    ) == pytest.approx(4.0 + 4.9 / 5.0)
