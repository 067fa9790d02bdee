"""A tick's row of the run log (armswing.experiment.tick_log): each named column holds the
quantity it names, written straight into the log's columns by the compiled writer."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from armswing.experiment.log import LogWriter
from armswing.experiment.tick_log import log_tick, torso_pitch_rad
from armswing.robot.actuator import ActuatorModel
from armswing.robot.robot import Robot
from armswing.sim.backend import Observation
from armswing.wbc import PointReference, References, RobotState


def _random_tick(robot: Robot, rng: np.random.Generator) -> tuple[RobotState, Observation]:
    q = pin.randomConfiguration(robot.model, -np.ones(robot.model.nq), np.ones(robot.model.nq))
    v = rng.normal(size=robot.nv)
    state = RobotState(robot).update(q, v)
    corners = robot.config.corners_in_foot_m.shape[0]
    contacts = np.zeros((2, corners), dtype=bool)
    contacts[1, 0] = True
    obs = Observation(
        time_s=float(rng.uniform(0.0, 3.0)),
        q=q,
        v=v,
        foot_wrenches_in_world=rng.normal(size=(2, 6)),
        corner_contacts=contacts,
        applied_torques_nm=rng.normal(size=robot.nu),
    )
    return state, obs


def test_each_column_holds_its_quantity(purple: Robot) -> None:
    rng = np.random.default_rng(11)
    actuators = ActuatorModel(purple.limits)
    log = LogWriter(purple.joint_names, capacity=4)
    com_ref = PointReference(rng.normal(size=3), rng.normal(size=3), rng.normal(size=3))
    ticks = []
    for k, (references, status) in enumerate(
        ((References(com=com_ref), "optimal"), (References(), "fallback_hold"))
    ):
        state, obs = _random_tick(purple, rng)
        tau_cmd = rng.normal(scale=50.0, size=purple.nu)
        tau_sent = rng.normal(scale=200.0, size=purple.nu)
        qdd = rng.normal(size=purple.nv)
        h = state.centroidal_momentum.copy()
        feet = [state.frame_placement_in_world(f).translation.copy() for f in purple.foot_frame_ids]
        pitch = torso_pitch_rad(state)
        log_tick(
            log, state, actuators, purple.foot_frame_ids, "jumping", obs, (False, True),
            tau_cmd, tau_sent, qdd, references, 0.25 * k, -1.5 * k, 3.0 + k, status,
        )  # fmt: skip
        ticks.append((state, obs, tau_cmd, tau_sent, qdd, h, feet, pitch, references, status))
    assert log.n == 2
    for i, (state, obs, tau_cmd, tau_sent, qdd, h, feet, pitch, refs, status) in enumerate(ticks):

        def col(name: str, i: int = i) -> float:
            return float(log.column(name)[i])

        assert col("time_s") == obs.time_s
        for a, (p, vel) in zip(
            "xyz",
            zip(state.com_position_in_world_m, h[:3] * (1.0 / purple.mass_kg), strict=True),
            strict=True,
        ):
            assert col(f"com_{a}_m") == p
            assert col(f"com_v{a}_m_per_s") == vel
        assert (col("hg_roll_n_m_s"), col("hg_pitch_n_m_s"), col("hg_yaw_n_m_s")) == tuple(h[3:])
        assert col("hg_pitch_rate_n_m") == 3.0 + i
        for k, a in enumerate(["x_m", "y_m", "z_m", "qx", "qy", "qz", "qw"]):
            assert col(f"base_{a}") == obs.q[k]
        assert col("torso_pitch_rad") == pitch
        applied = actuators.apply(tau_sent, obs.v[6:])
        for j, name in enumerate(purple.joint_names):
            assert col(f"q_{name}_rad") == obs.q[7 + j]
            assert col(f"qd_{name}_rad_s") == obs.v[6 + j]
            assert col(f"tau_cmd_{name}_nm") == tau_cmd[j]
            assert col(f"tau_{name}_nm") == applied[j]
            assert col(f"qdd_cmd_{name}_rad_s2") == qdd[6 + j]
        for f, foot in enumerate(("left", "right")):
            for a in range(3):
                assert col(f"grf_{foot}_{'xyz'[a]}_n") == obs.foot_wrenches_in_world[f, a]
                assert col(f"foot_{foot}_{'xyz'[a]}_m") == feet[f][a]
        assert list(log.column("contact_left")) == [False, False]
        assert list(log.column("contact_right")) == [True, True]
        if refs.com is not None:
            assert col("ref_com_x_m") == refs.com.position_m[0]
            assert col("ref_com_z_m") == refs.com.position_m[2]
            assert col("ref_com_vx_m_per_s") == refs.com.velocity_m_s[0]
            assert col("ref_com_vz_m_per_s") == refs.com.velocity_m_s[2]
        else:
            for name in ("ref_com_x_m", "ref_com_z_m", "ref_com_vx_m_per_s", "ref_com_vz_m_per_s"):
                assert math.isnan(col(name))
        assert col("ref_hg_pitch_n_m_s") == -1.5 * i
        assert col("ref_flywheel_rad") == 0.25 * i
        assert bool(log.column("fallback")[i]) == (status != "optimal")
        assert log.column("qp_status")[i] == ("ok" if status == "optimal" else status)
        assert log.column("phase")[i] == "jumping"
