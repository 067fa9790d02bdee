"""Nonsense targets are refused before any solve; infeasible ones say what stops them."""

from __future__ import annotations

import math

import pytest

from armswing.errors import ArmswingError, InfeasibleJumpError
from armswing.fslip import InvalidJumpTargetError, JumpPlanner, JumpTarget, reachable_range
from armswing.fslip.transcription import StanceNlp


@pytest.fixture
def no_solve(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("the planner solved an NLP for a target it should refuse first")

    monkeypatch.setattr(StanceNlp, "solve", refuse)


@pytest.mark.parametrize(
    ("height", "distance", "message"),
    [
        (-0.1, 0.1, r"jump height_m = -0.1 must be > 0"),
        (0.0, 0.1, r"jump height_m = 0.0 must be > 0"),
        (math.nan, 0.1, r"jump height_m = nan must be a finite number"),
        (0.15, math.inf, r"jump distance_m = inf must be a finite number"),
        ("high", 0.1, r"jump height_m = 'high' must be a number"),
    ],
)
def test_nonsense_targets_are_refused(height: object, distance: object, message: str) -> None:
    with pytest.raises(InvalidJumpTargetError, match=message) as info:
        JumpTarget(height, distance)  # type: ignore[arg-type]
    assert isinstance(info.value, ValueError) and isinstance(info.value, ArmswingError)


def test_too_high_is_refused_before_solving(planner: JumpPlanner, no_solve: None) -> None:
    reach = reachable_range(planner.params, planner.settings, 1.5)
    with pytest.raises(InfeasibleJumpError) as info:
        planner.plan(JumpTarget(1.5, 0.1))
    text = str(info.value)
    assert "jump height 1.5 m is out of reach: the leg force limit" in text
    assert f"reachable height in (0, {reach.height_max_m:.3f}] m" in text
    assert "\n" not in text


def test_too_far_is_refused_before_solving(planner: JumpPlanner, no_solve: None) -> None:
    reach = reachable_range(planner.params, planner.settings, 0.15)
    with pytest.raises(InfeasibleJumpError) as info:
        planner.plan(JumpTarget(0.15, 5.0))
    assert "jump distance 5 m is out of reach at height 0.15 m" in str(info.value)
    d = reach.distance_max_m
    assert f"reachable distance in [{-d:.3f}, {d:.3f}] m" in str(info.value)
    with pytest.raises(InfeasibleJumpError, match=r"jump distance -5 m is out of reach"):
        planner.plan(JumpTarget(0.15, -5.0))  # backwards alike


def test_reachable_height_bound_is_physical(planner: JumpPlanner) -> None:
    """The bound is the ballistic apex after pushing with the largest vertical force over
    the whole stroke: a constant-force push of h_max must need exactly that force."""
    p = planner.params
    h_max = reachable_range(p, planner.settings, 0.1).height_max_m
    g, z0 = p.gravity_m_s2, p.leg_length_crouch_m * math.cos(p.leg_angle_crouch_rad)
    vz_sq = 2 * g * (p.com_height_standing_m + h_max - p.leg_length_extended_m)
    force = p.mass_kg * (vz_sq / (2 * (p.leg_length_extended_m - z0)) + g)
    assert force == pytest.approx(
        p.leg_force_limit_n + p.flywheel_torque_limit_nm / p.leg_length_crouch_m
    )


def test_solver_infeasibility_names_the_limits(planner: JumpPlanner) -> None:
    """Within the necessary bounds but beyond what the limits allow: the error names the
    phase, the violated constraint and the limits at their bounds."""
    with pytest.raises(InfeasibleJumpError) as info:
        planner.plan(JumpTarget(0.15, 0.8))
    text = str(info.value)
    assert text.startswith(
        "no jumping-phase trajectory for height 0.15 m, distance 0.8 m within the limits: "
    )
    assert " with bound on " in text or "(eq. 10)" in text or "(eq. 4)" in text
    assert "necessary bounds: height <= " in text and "\n" not in text
