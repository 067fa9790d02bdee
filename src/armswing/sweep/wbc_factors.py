"""The ``[wbc]`` settings of a jump config as sweep factors.

A factor ``wbc.<setting>`` sets a number of the ``[wbc]`` table for every phase
(``wbc.com.kp``, ``wbc.acceleration_regularisation``, ``wbc.arm_hold.kp_1_s2``), and
``wbc.<phase>.<setting>`` for one controller phase only (``wbc.landing.torso_level.weight``,
``wbc.jumping.com.kp``), named as in the TOML (:mod:`armswing.wbc.overrides`). The
settings are the numbers of :class:`~armswing.wbc.config.WbcConfig`; the profile and the
extra-task switches are the factors ``controller`` and ``controller_switches.<switch>``.
"""

from __future__ import annotations

import functools
from dataclasses import fields, is_dataclass
from typing import Any

from armswing.errors import ConfigError
from armswing.wbc.config import WbcConfig
from armswing.wbc.profiles import CONTROLLER_PHASES

PREFIX = "wbc."


def _leaves(config: Any) -> list[str]:
    """The dotted paths of every number of the dataclass ``config``."""
    out: list[str] = []
    for f in fields(config):
        value = getattr(config, f.name)
        if is_dataclass(value):
            out += [f"{f.name}.{leaf}" for leaf in _leaves(value)]
        else:
            out.append(f.name)
    return out


@functools.cache
def wbc_settings() -> tuple[str, ...]:
    """The dotted paths of the numbers of a ``[wbc]`` table (``com.kp``, ...)."""
    return tuple(_leaves(WbcConfig()))


@functools.cache
def wbc_factors() -> tuple[str, ...]:
    """Every ``wbc.*`` factor name: each setting global, then per controller phase."""
    settings = wbc_settings()
    per_phase = [f"{phase}.{s}" for phase in CONTROLLER_PHASES for s in settings]
    return tuple(PREFIX + s for s in (*settings, *per_phase))


def is_wbc_factor(name: str) -> bool:
    return name.startswith(PREFIX)


def _options(config: Any) -> list[str]:
    return sorted(f.name for f in fields(config))


def unknown_wbc_factor_message(source: str, name: str) -> str:
    """One line: which part of the unknown ``wbc.*`` factor ``name`` is wrong, and the
    keys that would be right at that place."""
    parts = name.removeprefix(PREFIX).split(".")
    where = "wbc"
    if parts and parts[0] in CONTROLLER_PHASES:
        where, parts = f"wbc.{parts[0]}", parts[1:]
    config: Any = WbcConfig()
    for k, part in enumerate(parts):
        known = _options(config)
        if where == "wbc":
            known = sorted([*known, *CONTROLLER_PHASES])
        if part not in known:
            return (
                f"{source}: unknown factor 'factors.{name}': '{part}' is not a setting of "
                f"{where}; known there: {known}"
            )
        value = getattr(config, part)
        where = f"{where}.{part}"
        if not is_dataclass(value):
            extra = ".".join(parts[k + 1 :])
            return (
                f"{source}: unknown factor 'factors.{name}': {where} is a number, it has no "
                f"setting '{extra}'"
            )
        config = value
    return (
        f"{source}: unknown factor 'factors.{name}': {where} is a table; name one of its "
        f"numbers: {_options(config)}"
    )


def with_wbc_setting(table: dict[str, Any], name: str, value: float) -> dict[str, Any]:
    """A copy of the ``[wbc]`` settings ``table`` with factor ``name`` (``wbc.<path>``) set
    to ``value``; the tables on the path are copied, ``table`` is left as it is."""
    head, *rest = name.removeprefix(PREFIX).split(".")
    out = dict(table)
    if not rest:
        out[head] = float(value)
        return out
    inner = out.get(head, {})
    out[head] = with_wbc_setting(dict(inner), PREFIX + ".".join(rest), value)
    return out


def check_wbc_factor(source: str, name: str) -> None:
    """Refuse an unknown ``wbc.*`` factor by name (see :func:`unknown_wbc_factor_message`)."""
    if name not in wbc_factors():
        raise ConfigError(unknown_wbc_factor_message(source, name))


__all__ = [
    "check_wbc_factor",
    "is_wbc_factor",
    "unknown_wbc_factor_message",
    "wbc_factors",
    "wbc_settings",
    "with_wbc_setting",
]
