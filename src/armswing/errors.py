"""The exceptions armswing raises for bad input.

Every message names what was wrong (file, field, value) and what would be right, so
that the CLI can print it on one line without a traceback.
"""

from __future__ import annotations


class ArmswingError(Exception):
    """Base class of every error armswing raises on purpose."""


class ConfigError(ArmswingError):
    """A configuration file (TOML) is missing, malformed or has a wrong field."""


class RobotModelError(ArmswingError):
    """A robot model file is missing, unreadable or not a floating-base biped."""


class InfeasibleJumpError(ArmswingError):
    """A requested jump cannot be made by the model within its limits."""


class SimulationError(ArmswingError):
    """A simulation run could not be carried out as configured."""


class OutputError(ArmswingError):
    """An output path cannot be written, or holds data armswing would overwrite."""
