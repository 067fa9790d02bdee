"""The second biped (minibiped: 13.1 kg, knees at 25 rad/s no-load) jumps 0.08 m / 0.05 m.

Its knees, not its torques, bound the jump: before the plan knew the joints' speed limits
(docs/paper-notes.md, "Leg speed limits") the plan took off on the extended leg, the knee
ran into its no-load speed in the last 30 ms of the push-off and the robot reached 0.027 m.
Checked from the logs: apex and rest-to-rest distance within 0.02 m, both feet on the
ground in the landing, at rest at the end, and no leg joint beyond its no-load speed.
"""

from __future__ import annotations

import numpy as np
import pytest

from armswing.experiment.run import JumpOutcome
from armswing.robot.robot import Robot
from robot_jumps import assert_lands_on_both_feet_and_rests, robot_jump

HEIGHT_M, DISTANCE_M, TOLERANCE_M = 0.08, 0.05, 0.02


@pytest.fixture(scope="module", params=["AS", "NAS"])
def jump(request: pytest.FixtureRequest) -> JumpOutcome:
    return robot_jump("minibiped", request.param, HEIGHT_M, DISTANCE_M)


def test_reaches_its_target(jump: JumpOutcome) -> None:
    result = jump.metadata["result"]
    assert abs(result["height_m"] - HEIGHT_M) <= TOLERANCE_M, result
    assert abs(result["distance_m"] - DISTANCE_M) <= TOLERANCE_M, result
    com_z = jump.log.column("com_z_m")
    assert com_z.max() - com_z[0] == pytest.approx(result["height_m"], abs=1e-9)


def test_lands_on_both_feet_and_rests(jump: JumpOutcome) -> None:
    assert_lands_on_both_feet_and_rests(jump)


def test_leg_joints_stay_below_their_no_load_speed(jump: JumpOutcome, minibiped: Robot) -> None:
    pushing = jump.log.column("phase") == "jumping"
    for i, name in enumerate(minibiped.joint_names):
        if minibiped.arm_mask[i]:
            continue
        speed = np.abs(jump.log.column(f"qd_{name}_rad_s")[pushing])
        assert speed.max() < minibiped.limits.speed_rad_s[i], name
