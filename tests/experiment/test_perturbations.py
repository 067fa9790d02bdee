"""Each perturbation of a run acts, and acts as said (issue: sweeps on Dask, item 1).

- a push's impulse equals the robot's momentum change over the push in flight;
- the actuation delay shifts the applied torques by exactly N ticks;
- the simulated mass scale changes MuJoCo's total mass and not Pinocchio's;
- the simulated friction bounds the sliding soles' force ratio at the new coefficient;
- the measurement noise is reproducible from its seed, and the log keeps the true state;
- the arm mass factor moves mass from the torso into the arms (total unchanged);
- a backward jump lands behind its start.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from armswing.errors import ConfigError, RobotModelError
from armswing.experiment.config import JumpConfig, load_jump_config
from armswing.experiment.perturbations import DelayLine, Perturbations
from armswing.experiment.run import JumpRun
from armswing.robot.robot import Robot, load_robot
from armswing.sim.mock_backend import MockBackend
from armswing.sim.mujoco_backend import MujocoBackend, SimConfig

GRAVITY_M_S2 = 9.81
# A short run: little standing, crouch and settling, and 0.3 s after touch-down.
SHORT = {"stand_s": 0.05, "crouch_s": 0.4, "settle_s": 0.05, "timeout_after_touchdown_s": 0.3}
# On the mock backend the robot never leaves the ground: the run ends at "rest" quickly.
MOCK = {"stand_s": 0.02, "crouch_s": 0.02, "settle_s": 0.01, "rest_dwell_s": 0.01}


def _mock_run(config: JumpConfig, robot: Robot):
    return JumpRun(config, backend=MockBackend(robot)).run()


def test_a_push_at_the_apex_changes_the_momentum_by_its_impulse() -> None:
    impulse = 5.0
    config = JumpConfig(
        **SHORT,
        perturbation={"push": {"at": "apex", "impulse_n_s": impulse, "duration_s": 0.02}},
    )
    outcome = JumpRun(config).run()
    pushes = [e for e in outcome.metadata["events"] if e["kind"] == "push"]
    assert len(pushes) == 1
    log, mass = outcome.log, outcome.metadata["mass_kg"]
    t = log.column("time_s")
    start = pushes[0]["time_s"]
    i0 = int(np.searchsorted(t, start - 1e-9))
    i1 = int(np.searchsorted(t, start + 0.02 - 1e-9))
    phase = log.column("phase")
    assert phase[i0] == phase[i1] == "flight"  # no ground force in the window
    # The apex: the first flight tick at which the CoM stops rising.
    vz = log.column("com_vz_m_per_s")
    assert vz[i0] <= 0.0 < vz[i0 - 1]
    dp_x = mass * (log.column("com_vx_m_per_s")[i1] - log.column("com_vx_m_per_s")[i0])
    dp_z = mass * (vz[i1] - vz[i0]) + mass * GRAVITY_M_S2 * (t[i1] - t[i0])
    assert dp_x == pytest.approx(-impulse, abs=5e-3)  # direction (-1, 0, 0)
    assert dp_z == pytest.approx(0.0, abs=5e-3)
    # Without the push, the same window conserves the horizontal momentum.
    still = JumpRun(JumpConfig(**SHORT)).run().log
    j0 = int(np.searchsorted(still.column("time_s"), start - 1e-9))
    vx = still.column("com_vx_m_per_s")
    assert mass * (vx[j0 + (i1 - i0)] - vx[j0]) == pytest.approx(0.0, abs=5e-3)


def test_the_actuation_delay_shifts_the_applied_torques_by_n_ticks(purple: Robot) -> None:
    n = 3
    outcome = _mock_run(JumpConfig(**MOCK, perturbation={"delay_ticks": n}), purple)
    log = outcome.log
    names = purple.joint_names
    cmd = np.stack([log.column(f"tau_cmd_{j}_nm") for j in names], axis=1)
    applied = np.stack([log.column(f"tau_{j}_nm") for j in names], axis=1)
    qd = np.stack([log.column(f"qd_{j}_rad_s") for j in names], axis=1)
    actuators = MockBackend(purple).actuators
    expected = np.array([actuators.apply(cmd[max(k - n, 0)], qd[k]) for k in range(len(cmd))])
    np.testing.assert_array_equal(applied, expected)
    # The command changes from tick to tick, so a shift by n - 1 would not match.
    wrong = np.array([actuators.apply(cmd[max(k - n + 1, 0)], qd[k]) for k in range(len(cmd))])
    assert np.abs(applied - wrong).max() > 1e-6
    assert outcome.metadata["config"]["perturbation"]["delay_ticks"] == n


def test_a_delay_in_seconds_is_whole_control_ticks() -> None:
    assert JumpConfig(perturbation={"delay_s": 0.004}).perturbation.delay_in_ticks(0.001) == 4
    with pytest.raises(ConfigError, match=r"delay_s = 0.0015 s is not a whole number"):
        JumpConfig(perturbation={"delay_s": 0.0015})
    line = DelayLine(2)
    out = [float(line.push(np.array([float(k)]))[0]) for k in range(5)]
    assert out == [0.0, 0.0, 0.0, 1.0, 2.0]


def test_the_mass_scale_changes_mujocos_mass_and_not_pinocchios(purple: Robot) -> None:
    nominal = MujocoBackend(purple)
    heavier = MujocoBackend(purple, SimConfig(mass_scale=1.1, body_mass_scale=(("torso", 2.0),)))
    m0 = float(nominal.model.body_subtreemass[0])
    torso = heavier.model.body("torso").id
    assert m0 == pytest.approx(purple.mass_kg, rel=1e-12)
    expected = 1.1 * m0 + 1.1 * float(nominal.model.body_mass[torso])
    assert float(heavier.model.body_subtreemass[0]) == pytest.approx(expected, rel=1e-12)
    assert purple.mass_kg == pytest.approx(m0, rel=1e-12)  # the controller's model is unchanged
    assert float(heavier.model.body_inertia[torso, 0]) == pytest.approx(
        2.2 * float(nominal.model.body_inertia[torso, 0]), rel=1e-12
    )
    with pytest.raises(ConfigError, match=r"unknown body 'no_such_body'"):
        MujocoBackend(purple, SimConfig(body_mass_scale=(("no_such_body", 2.0),)))


@pytest.mark.parametrize("friction", [None, 0.2, 0.5])
def test_sliding_soles_feel_the_simulated_friction(purple: Robot, friction: float | None) -> None:
    """A robot thrown sideways onto the floor slides: |F_t| / F_n equals the coefficient."""
    sim = MujocoBackend(purple, SimConfig(friction=friction))
    v = np.zeros(purple.nv)
    v[0] = 1.5  # sliding forwards
    sim.reset(purple.posture("standing"), v)
    tangential = normal = 0.0
    for _ in range(15):
        obs = sim.step(np.zeros(purple.nu))
        force = obs.foot_wrenches_in_world[:, :3].sum(axis=0)
        tangential += float(np.hypot(force[0], force[1]))
        normal += float(force[2])
    assert normal > 0.0
    expected = purple.config.friction if friction is None else friction
    assert tangential / normal == pytest.approx(expected, rel=0.03)


def test_noise_is_reproducible_from_its_seed_and_the_log_keeps_the_truth(purple: Robot) -> None:
    def noisy(seed: int) -> JumpConfig:
        return JumpConfig(
            **MOCK,
            perturbation={
                "noise": {
                    "joint_position_rad": 0.01,
                    "joint_velocity_rad_s": 0.1,
                    "base_orientation_rad": 0.01,
                    "base_angular_velocity_rad_s": 0.1,
                    "seed": seed,
                }
            },
        )

    def torques(outcome) -> np.ndarray:
        return np.stack([outcome.log.column(f"tau_cmd_{j}_nm") for j in purple.joint_names])

    a, b, c = (_mock_run(noisy(s), purple) for s in (7, 7, 8))
    clean = _mock_run(JumpConfig(**MOCK), purple)
    np.testing.assert_array_equal(torques(a), torques(b))
    assert np.abs(torques(a) - torques(c)).max() > 1e-3
    assert np.abs(torques(a) - torques(clean)).max() > 1e-3
    # The mock robot does not move: the logged (true) joint angles are the standing ones.
    standing = purple.posture("standing")[7:]
    for i, joint in enumerate(purple.joint_names):
        np.testing.assert_array_equal(a.log.column(f"q_{joint}_rad"), standing[i])


def test_the_arm_mass_factor_moves_torso_mass_into_the_arms() -> None:
    nominal, heavy = load_robot(None), load_robot(None, arm_mass_scale=2.0)
    assert heavy.mass_kg == pytest.approx(nominal.mass_kg, rel=1e-12)
    arm_joints = [2 + int(i) for i in np.flatnonzero(nominal.arm_mask)]
    arm_mass = sum(nominal.model.inertias[j].mass for j in arm_joints)
    assert sum(heavy.model.inertias[j].mass for j in arm_joints) == pytest.approx(2.0 * arm_mass)
    assert heavy.model.inertias[1].mass == pytest.approx(nominal.model.inertias[1].mass - arm_mass)
    np.testing.assert_allclose(
        heavy.limits.torque_nm[heavy.arm_mask], 2.0 * nominal.limits.torque_nm[nominal.arm_mask]
    )
    np.testing.assert_array_equal(
        heavy.limits.torque_nm[~heavy.arm_mask], nominal.limits.torque_nm[~nominal.arm_mask]
    )
    sim = MujocoBackend(heavy)
    assert float(sim.model.body_subtreemass[0]) == pytest.approx(nominal.mass_kg, rel=1e-12)
    with pytest.raises(RobotModelError, match=r"arm_mass_scale 9 moves .* use a scale below"):
        load_robot(None, arm_mass_scale=9.0)


def test_a_backward_jump_lands_behind_its_start() -> None:
    outcome = JumpRun(JumpConfig(distance_m=-0.1, timeout_after_touchdown_s=1.5)).run()
    result = outcome.metadata["result"]
    assert result["end"] == "rest" and not result["fell"]
    assert result["distance_m"] == pytest.approx(-0.1, abs=0.02)
    assert result["height_m"] == pytest.approx(0.15, abs=0.02)


def test_perturbation_tables_are_read_and_refused_by_name(tmp_path: Path) -> None:
    good = tmp_path / "push.toml"
    good.write_text(
        "[jump]\narm_mass_scale = 2.0\n"
        "[perturbation]\nmass_scale = 1.05\nfriction = 0.6\ndelay_ticks = 2\n"
        "[perturbation.body_mass_scale]\ntorso = 1.2\n"
        '[perturbation.push]\nat = "touchdown"\nimpulse_n_s = 5.0\ndirection = [-1.0, 0.0, 0.0]\n'
        "[perturbation.noise]\njoint_position_rad = 0.001\nseed = 3\n"
    )
    config = load_jump_config(good)
    p = config.perturbation
    assert (p.model.mass_scale, p.model.friction, p.delay_ticks) == (1.05, 0.6, 2)
    assert p.model.body_mass_scale == {"torso": 1.2}
    assert (p.push.at, p.push.impulse_n_s, p.noise.seed) == ("touchdown", 5.0, 3)
    assert config.arm_mass_scale == 2.0
    assert JumpConfig.from_dict(config.to_dict()) == config
    cases = {
        "[perturbation]\nmas_scale = 1.1\n": r"unknown key 'perturbation.mas_scale'",
        "[perturbation.push]\nat = 'landing'\n": r"perturbation.push.at must be 'none', one of",
        "[perturbation.push]\nimpulse = 3.0\n": r"unknown key 'perturbation.push.impulse'",
        "[perturbation.noise]\nseed = -1\n": r"perturbation.noise.seed must be an integer >= 0",
        "[perturbation]\nfriction = 0.0\n": r"perturbation.friction must be > 0",
        "[perturbation]\ndelay_ticks = 1\ndelay_s = 0.001\n": r"set one of delay_ticks and",
        "[jump]\narm_mass_scale = 0.0\n": r"'arm_mass_scale' must be > 0",
    }
    for text, message in cases.items():
        bad = tmp_path / "bad.toml"
        bad.write_text(text)
        with pytest.raises(ConfigError, match=message):
            load_jump_config(bad)
    assert not Perturbations().enabled
