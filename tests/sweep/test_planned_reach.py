"""The planners' highest jump (:mod:`armswing.planning.reach`): the better of several starts,
a start that finds no jump left out."""

from __future__ import annotations

import pytest

from armswing.errors import ConfigError, InfeasibleJumpError
from armswing.planning.reach import best_of_starts, highest_planned_jump_m


def _fails() -> float:
    raise InfeasibleJumpError("no jump")


def test_the_best_start_wins_and_a_failed_start_is_left_out() -> None:
    assert best_of_starts([lambda: 0.077, lambda: 1.38]) == 1.38
    assert best_of_starts([_fails, lambda: 0.4]) == 0.4
    with pytest.raises(InfeasibleJumpError, match="no jump"):
        best_of_starts([_fails, _fails])


def test_an_unknown_planner_is_refused_by_name(purple) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ConfigError, match=r"planner must be one of \['fslip', 'wholebody'\]"):
        highest_planned_jump_m(purple, "fslp", 0.1, True)
