"""armswing: swing arms for highly dynamic biped jumps.

Reference implementation of "Highly dynamic locomotion control of biped robot
enhanced by swing arms": F-SLIP planning, a QP whole-body controller, MuJoCo
simulation of the biped Purple with and without arm swing, and the paper's
evaluation system.
"""

from armswing.errors import (
    ArmswingError,
    ConfigError,
    InfeasibleJumpError,
    RobotModelError,
    SimulationError,
)

__version__ = "0.1.0"

__all__ = [
    "ArmswingError",
    "ConfigError",
    "InfeasibleJumpError",
    "RobotModelError",
    "SimulationError",
    "__version__",
]
