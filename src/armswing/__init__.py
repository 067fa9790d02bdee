"""armswing: swing arms for highly dynamic biped jumps.

Reference implementation of "Highly dynamic locomotion control of biped robot
enhanced by swing arms": F-SLIP planning, a QP whole-body controller, MuJoCo
simulation of the biped Purple with and without arm swing, and the paper's
evaluation system.
"""

import logging

from armswing.errors import (
    ArmswingError,
    ConfigError,
    InfeasibleJumpError,
    RobotModelError,
    SimulationError,
)

__version__ = "0.1.0"

# Before any compiled function is loaded from numba's cache: drop it if a file it depends
# on changed (numba checks a function's own file only).
from armswing.numba_cache import clear_if_sources_changed

clear_if_sources_changed()

# A library does not print: events (e.g. QP fallbacks) go to the run log; an application
# that wants them on the console configures the "armswing" logger.
logging.getLogger("armswing").addHandler(logging.NullHandler())

__all__ = [
    "ArmswingError",
    "ConfigError",
    "InfeasibleJumpError",
    "RobotModelError",
    "SimulationError",
    "__version__",
]
