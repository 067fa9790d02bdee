"""The planners' highest jump (:mod:`armswing.planning.reach`): for the whole-body AS jump
the better of two starts (:func:`armswing.wholebody.reach.best_as_plan`), a start that finds
no jump left out."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import pytest

from armswing.errors import ConfigError, InfeasibleJumpError
from armswing.planning.reach import highest_planned_jump_m
from armswing.wholebody.reach import best_as_plan


class _Planner:
    """Two starts with given apexes (None: that start finds no jump)."""

    def __init__(self, own: float | None, from_held: float | None) -> None:
        self.own, self.from_held = own, from_held

    @staticmethod
    def _plan(apex: float | None) -> Any:
        if apex is None:
            raise InfeasibleJumpError("no jump")
        return SimpleNamespace(apex_m=apex)

    def highest_jump(self, distance_m: float, arm_swing: bool) -> Any:
        return self._plan(self.own)

    def highest_jump_from(self, plan: Any, distance_m: float) -> Any:
        return self._plan(self.from_held)


def test_the_better_start_wins_and_a_failed_start_is_left_out() -> None:
    held = SimpleNamespace(apex_m=0.64)
    assert best_as_plan(_Planner(0.077, 1.38), held, 0.1).apex_m == 1.38  # type: ignore[arg-type]
    assert best_as_plan(_Planner(1.06, 0.9), held, 0.1).apex_m == 1.06  # type: ignore[arg-type]
    assert best_as_plan(_Planner(None, 0.7), held, 0.1).apex_m == 0.7  # type: ignore[arg-type]
    with pytest.raises(InfeasibleJumpError, match="no jump"):
        best_as_plan(_Planner(None, None), held, 0.1)  # type: ignore[arg-type]


def test_an_unknown_planner_is_refused_by_name(purple) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ConfigError, match=r"planner must be one of \['fslip', 'wholebody'\]"):
        highest_planned_jump_m(purple, "fslp", 0.1, True)
