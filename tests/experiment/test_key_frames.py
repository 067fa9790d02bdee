"""Key times of a jump from a synthetic phase column and CoM height with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from armswing.errors import SimulationError
from armswing.experiment.key_frames import KEY_FRAMES, key_times_from_log

DT_S = 0.01


def synthetic_log() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """stand 0-0.2, crouch 0.2-0.5 (down to 0.60 m at 0.45), jumping 0.5-0.7, flight
    0.7-1.0 (apex 0.92 m at 0.85), landing 1.0-1.5."""
    times_s = np.round(np.arange(0.0, 1.5, DT_S), 6)
    phases = np.select(
        [times_s < 0.2, times_s < 0.5, times_s < 0.7, times_s < 1.0],
        ["stand", "crouch", "jumping", "flight"],
        "landing",
    )
    com_z_m = np.full(times_s.shape, 0.74)
    com_z_m[(times_s >= 0.2) & (times_s < 0.7)] = 0.65
    com_z_m[np.isclose(times_s, 0.45)] = 0.60
    flight = phases == "flight"
    com_z_m[flight] = 0.92 - 10.0 * (times_s[flight] - 0.85) ** 2
    return times_s, phases, com_z_m


def test_key_times_of_synthetic_jump() -> None:
    key = key_times_from_log(*synthetic_log())
    assert tuple(key) == KEY_FRAMES
    assert key["crouch"] == pytest.approx(0.45)
    assert key["take-off"] == pytest.approx(0.70)
    assert key["apex"] == pytest.approx(0.85)
    assert key["touch-down"] == pytest.approx(1.00)
    assert key["rest"] == pytest.approx(1.49)


def test_phases_as_a_list_of_str() -> None:
    times_s, phases, com_z_m = synthetic_log()
    assert key_times_from_log(times_s, list(phases), com_z_m) == key_times_from_log(
        times_s, phases, com_z_m
    )


def test_apex_ignores_a_second_flight_after_touch_down() -> None:
    times_s, phases, com_z_m = synthetic_log()
    bounce = times_s >= 1.3
    phases = phases.copy()
    phases[bounce] = "flight"
    com_z_m = com_z_m.copy()
    com_z_m[bounce] = 2.0
    assert key_times_from_log(times_s, phases, com_z_m)["apex"] == pytest.approx(0.85)


def test_log_without_flight_is_refused() -> None:
    times_s, phases, com_z_m = synthetic_log()
    phases = np.where(phases == "flight", "jumping", phases)
    with pytest.raises(SimulationError, match="the log has no 'flight' phase"):
        key_times_from_log(times_s, phases, com_z_m)


def test_log_without_landing_is_refused() -> None:
    times_s, phases, com_z_m = synthetic_log()
    phases = np.where(phases == "landing", "flight", phases)
    with pytest.raises(SimulationError, match="no 'landing' phase after 'flight'"):
        key_times_from_log(times_s, phases, com_z_m)


def test_unknown_phase_and_bad_shapes_are_refused() -> None:
    times_s, phases, com_z_m = synthetic_log()
    phases = phases.copy()
    phases[3] = "hop"
    with pytest.raises(SimulationError, match="unknown phase\\(s\\) 'hop' in the log"):
        key_times_from_log(times_s, phases, com_z_m)
    with pytest.raises(SimulationError, match="expected three 1-D arrays of one length"):
        key_times_from_log(times_s, phases[:-1], com_z_m)
