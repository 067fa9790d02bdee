"""The torque-speed rows of the program are the actuator model's bounds, exactly."""

from __future__ import annotations

import numpy as np
import pytest

from armswing.robot.actuator import ActuatorConfig, ActuatorModel
from armswing.robot.robot import ActuatorLimits
from armswing.wholebody.transcription import torque_speed_rows


@pytest.mark.parametrize("fraction", [1.0, 0.85])
@pytest.mark.parametrize("braking_full_torque", [True, False])
def test_rows_hold_exactly_where_the_actuator_model_allows(
    braking_full_torque: bool, fraction: float
) -> None:
    """Inside the rows exactly where ``|tau| <= fraction x`` the model's bound."""
    peak, no_load, knee = 120.0, 30.0, 0.4
    actuator = ActuatorModel(
        ActuatorLimits(np.array([peak]), np.array([no_load]), knee),
        ActuatorConfig(braking_full_torque=braking_full_torque),
    )
    span = no_load * (1.0 - knee)
    rng = np.random.default_rng(3)
    # Within the no-load speed (the program bounds |w| there: beyond it the model clips its
    # available torque to 0, the rows would ask for the reverse torque).
    speeds = rng.uniform(-no_load, no_load, 4000)
    torques = rng.uniform(-1.2 * peak, 1.2 * peak, 4000)
    for w, tau in zip(speeds, torques, strict=True):
        lower, upper = fraction * np.asarray(actuator.torque_bounds_nm(np.array([w])))
        rows = [
            float(e)
            for e, _ in torque_speed_rows(
                w, tau, peak, no_load, span, braking_full_torque, fraction
            )
        ]
        inside = bool(lower[0] <= tau <= upper[0])
        assert (min(rows) >= 0.0) == inside, (w, tau, lower, upper, rows)
    # On the curve: the binding row is 0 exactly.
    for w in (0.5 * no_load + 1.0, 0.9 * no_load):
        upper = fraction * actuator.torque_bounds_nm(np.array([w]))[1][0]
        rows = [
            float(e)
            for e, _ in torque_speed_rows(
                w, upper, peak, no_load, span, braking_full_torque, fraction
            )
        ]
        assert min(rows) == pytest.approx(0.0, abs=1e-12)
