"""The closed loop: observe -> controller -> torques -> step, at the backend's control period."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from armswing.sim.backend import Backend, Observation

Policy = Callable[[Observation], np.ndarray]
"""A controller as the loop sees it: an observation in, joint torques (nu,) [N m] out."""


def run_closed_loop(
    backend: Backend, policy: Policy, duration_s: float, observation: Observation | None = None
) -> list[Observation]:
    """Run ``policy`` on ``backend`` for ``duration_s``; returns every observation (incl. the first).

    Args:
        backend: A backend already reset to the initial state.
        policy: Observation -> torques; called once per control period.
        duration_s: Simulated time [s].
        observation: The current observation (default: ``backend.observe()``).
    """
    obs = backend.observe() if observation is None else observation
    log = [obs]
    for _ in range(round(duration_s / backend.control_dt_s)):
        obs = backend.step(policy(obs))
        log.append(obs)
    return log
