"""A frozen dataclass of WBC settings with the values of a table, checked key by key.

:func:`apply_table` is what :mod:`armswing.wbc.overrides` (a run's ``[wbc]`` table) and
:mod:`armswing.wbc.profiles` (the phases' own settings, ``phases.toml``) both apply: a
nested config is a sub-table, every other value a finite number; an unknown key or a value
of the wrong type is refused by name.
"""

from __future__ import annotations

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
)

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
