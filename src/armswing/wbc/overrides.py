"""WBC settings from a table (TOML ``[wbc]`` or a Python dict), checked key by key.

A table mirrors :class:`~armswing.wbc.config.WbcConfig`: a task's gains are a sub-table
(``com = {weight = 100, kp = 150, kd = 25}``), the constraints' settings too
(``contact``, ``joint_limits``, ``arm_hold``), the regularisation weights are numbers. A
sub-table named after a controller phase (``stand``, ``jumping`` (the push-off),
``flight``, ``landing``) holds the same keys for that phase only, applied after the
profile's own settings of the phase. Unknown keys and wrong types are refused by name.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from armswing.errors import ConfigError
from armswing.wbc.config import (
    WbcConfig,
)
from armswing.wbc.config_table import apply_table
from armswing.wbc.profiles import CONTROLLER_PHASES, PhaseWbc


def split_phases(table: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
    """The global keys of a ``[wbc]`` settings table, and its per-phase sub-tables."""
    for name, value in table.items():
        if name in CONTROLLER_PHASES and not isinstance(value, Mapping):
            raise ConfigError(f"'wbc.{name}' must be a table of that phase's settings")
    common = {k: v for k, v in table.items() if k not in CONTROLLER_PHASES}
    phases = {k: dict(v) for k, v in table.items() if k in CONTROLLER_PHASES}
    return common, phases


def base_config(table: Mapping[str, Any]) -> WbcConfig:
    """The WBC settings shared by every phase: the defaults with the table's global keys."""
    common, _ = split_phases(table)
    return apply_table(WbcConfig(), common, "wbc")


def phase_with_overrides(phase: PhaseWbc, table: Mapping[str, Any]) -> PhaseWbc:
    """A profile's phase with the table's per-phase keys of that phase applied."""
    _, phases = split_phases(table)
    overrides = phases.get(phase.phase)
    if not overrides:
        return phase
    return dataclasses.replace(
        phase, config=apply_table(phase.config, overrides, f"wbc.{phase.phase}")
    )


__all__ = ["apply_table", "base_config", "phase_with_overrides", "split_phases"]
