"""The planners by name: ``armswing ... --planner NAME``, a jump config's ``planner`` and the
sweep factor ``planner`` pick one of :data:`PLANNERS`.

A new planner is an adapter to :class:`~armswing.planning.interface.Planner` (its plan an
adapter to :class:`~armswing.planning.interface.JumpPlan`) and one entry here. For the
whole-body optimiser (``armswing.wholebody``, a ``WholeBodyPlan`` of knot arrays with a
``sample(t)``): a module ``armswing/planning/wholebody.py`` whose plan's ``push_off``,
``flight`` and ``landing`` turn ``sample(t)`` into the samples (the CoM and the pitch
momentum, the feet from the CoM in flight, and the :class:`~armswing.planning.interface.
WholeBodyExtras`: every joint's q and v, the centroidal momentum, the contact forces), and
``"wholebody": WholeBodyPlanner()`` below; ``plans_series = False`` until it plans rebounds
(a series config naming it is then refused by name). The ``--planner`` choices, the jump
config's ``planner`` and the sweep factor follow this table.
"""

from __future__ import annotations

from collections.abc import Mapping

from armswing.errors import ConfigError
from armswing.planning.fslip import FslipPlanner
from armswing.planning.interface import Planner
from armswing.planning.wholebody import WholeBodyJumpPlanner

DEFAULT_PLANNER = "fslip"

PLANNERS: Mapping[str, Planner] = {
    "fslip": FslipPlanner(),
    "wholebody": WholeBodyJumpPlanner(),
}
"""Every planner, by its name."""


def planner_names() -> tuple[str, ...]:
    """The planners' names, the default first."""
    return tuple(PLANNERS)


def check_planner_name(name: object, where: str = "planner") -> str:
    """``name`` if it names a planner; else a one-line :class:`ConfigError` saying where."""
    if not isinstance(name, str) or name not in PLANNERS:
        raise ConfigError(f"{where} must be one of {list(PLANNERS)}, got {name!r}")
    return name


def planner_named(name: str) -> Planner:
    """The planner called ``name`` (:data:`PLANNERS`)."""
    return PLANNERS[check_planner_name(name)]


__all__ = ["DEFAULT_PLANNER", "PLANNERS", "check_planner_name", "planner_named", "planner_names"]
