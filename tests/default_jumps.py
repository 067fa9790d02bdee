"""The nominal jumps shared by the test modules (h = 0.15 m, d = 0.1 m).

Both controller profiles, AS and NAS, are simulated once per test session, with every QP
solution's residuals recorded. The modules that read them carry the xdist group
:data:`DEFAULT_JUMPS_GROUP`, so that with ``--dist loadgroup`` (the Makefile's) they run in
one worker and each jump is simulated once.
"""

from __future__ import annotations

from armswing.experiment.config import JumpConfig
from armswing.experiment.run import JumpOutcome, JumpRun

DEFAULT_JUMPS_GROUP = "default_jumps"
_DEFAULT_JUMPS: dict[tuple[str, str], JumpOutcome] = {}


def default_jump(profile: str, scenario: str) -> JumpOutcome:
    """The nominal jump of ``profile`` and ``scenario``, with its residuals."""
    key = (profile, scenario)
    if key not in _DEFAULT_JUMPS:
        config = JumpConfig(scenario=scenario, controller=profile)
        _DEFAULT_JUMPS[key] = JumpRun(config, check_residuals=True).run()
    return _DEFAULT_JUMPS[key]
