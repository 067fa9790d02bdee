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
import math
from collections.abc import Mapping
from dataclasses import fields, is_dataclass, replace
from typing import Any, TypeVar

from armswing.errors import ConfigError
from armswing.wbc.config import (
    ContactConfig,
    JointHoldConfig,
    JointLimitConfig,
    TaskGains,
    TorsoBoundGains,
    WbcConfig,
)
from armswing.wbc.profiles import CONTROLLER_PHASES, PhaseWbc

T = TypeVar("T")

_NESTED: dict[str, type] = {
    "TaskGains": TaskGains,
    "TorsoBoundGains": TorsoBoundGains,
    "ContactConfig": ContactConfig,
    "JointLimitConfig": JointLimitConfig,
    "JointHoldConfig": JointHoldConfig,
}


def apply_table(config: T, table: Mapping[str, Any], where: str) -> T:
    """``config`` (a frozen dataclass) with the values of ``table`` replaced, recursively.

    Raises:
        ConfigError: A key is not a field (the message lists the known ones), or a value
            has the wrong type, or the resulting config refuses it.
    """
    assert is_dataclass(config)
    known = {f.name: f for f in fields(config)}
    changes: dict[str, Any] = {}
    for key, value in table.items():
        if key not in known:
            raise ConfigError(f"unknown key '{where}.{key}'; known keys are {sorted(known)}")
        kind = str(known[key].type)
        current = getattr(config, key)
        if kind in _NESTED:
            if not isinstance(value, Mapping):
                raise ConfigError(f"'{where}.{key}' must be a table, got {value!r}")
            changes[key] = apply_table(current, value, f"{where}.{key}")
        else:
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ConfigError(f"'{where}.{key}' must be a number, got {value!r}")
            if not math.isfinite(value):
                raise ConfigError(f"'{where}.{key}' must be finite, got {value!r}")
            changes[key] = float(value)
    try:
        return replace(config, **changes)  # type: ignore[type-var]
    except ConfigError as e:
        raise ConfigError(f"'{where}': {e}") from None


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
