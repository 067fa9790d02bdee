"""The take-off budget of a simulated jump (:mod:`armswing.evaluation.takeoff`): the base
twist recovered from the centroidal momentum, closed-form cases of the apex split, the work
and the arms' momentum, and the work-energy balance of the nominal jump's push-off."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from armswing.evaluation.takeoff import (
    apex_split_m,
    arm_momentum_kg_m_s,
    full_velocity,
    group_work_j,
    push_off_window,
    robot_of_run,
    takeoff_budget_of_run,
    takeoff_document,
    takeoff_table,
)
from armswing.experiment.run_files import save_outcome
from armswing.experiment.run_log import Run, load_run
from armswing.robot.info import BASE_NV
from armswing.robot.robot import Robot
from default_jumps import DEFAULT_JUMPS_GROUP, default_jump


def test_the_base_twist_is_recovered_from_the_centroidal_momentum(purple: Robot) -> None:
    rng = np.random.default_rng(3)
    model, data = purple.model, purple.data
    for _ in range(5):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        v = rng.normal(size=model.nv)
        h = pin.computeCentroidalMomentum(model, data, q, v)
        com_v = np.array(h.linear) / purple.mass_kg
        got = full_velocity(purple, q, v[BASE_NV:], com_v, np.array(h.angular))
        np.testing.assert_allclose(got, v, atol=1e-9)


def test_the_apex_splits_into_take_off_height_and_the_speeds_height() -> None:
    apex, height, speed = apex_split_m(0.92, 2.0, 0.90, 9.81)
    assert height == pytest.approx(0.02)
    assert speed == pytest.approx(4.0 / (2 * 9.81))
    assert apex == pytest.approx(height + speed)
    assert apex_split_m(0.92, -0.5, 0.90, 9.81)[2] == 0.0  # falling: no height from speed


def test_group_work_integrates_the_masked_joints_power() -> None:
    t = np.linspace(0.0, 0.5, 501)
    tau = np.column_stack([np.full(501, 10.0), np.full(501, 3.0)])
    qd = np.column_stack([np.full(501, 2.0), t])  # 20 W; 3 t W
    assert group_work_j(t, tau, qd, np.array([True, False])) == pytest.approx(20.0 * 0.5)
    assert group_work_j(t, tau, qd, np.array([False, True])) == pytest.approx(1.5 * 0.25)


def test_the_arms_momentum_is_their_mass_times_a_translation_of_the_whole(purple: Robot) -> None:
    q = purple.posture("standing")
    v = np.zeros(purple.nv)
    v[:3] = [0.3, 0.0, 1.2]  # the base's linear velocity, in the base frame
    rotation = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    model = purple.model
    arm_ids = {model.getJointId(n) for n in purple.config.arm_joints}
    arm_mass = sum(model.inertias[j].mass for j in arm_ids)
    np.testing.assert_allclose(
        arm_momentum_kg_m_s(purple, q, v), arm_mass * rotation @ v[:3], atol=1e-12
    )


def test_a_run_that_never_took_off_has_no_window() -> None:
    assert push_off_window(np.array(["stand", "crouch", "jumping", "jumping"])) is None
    assert push_off_window(np.array(["stand", "jumping", "flight"])) == (1, 2)


@pytest.fixture(scope="module")
def nominal_pair(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Run]:
    out: dict[str, Run] = {}
    for scenario in ("AS", "NAS"):
        path = Path(tmp_path_factory.mktemp("takeoff")) / scenario
        out[scenario] = load_run(save_outcome(default_jump("armswing", scenario), path))
    return out


@pytest.mark.xdist_group(DEFAULT_JUMPS_GROUP)
def test_the_joints_work_and_gravitys_explain_the_take_off_kinetic_energy(
    nominal_pair: dict[str, Run],
) -> None:
    """The work-energy theorem over the push-off: what the joints and gravity do accounts
    for the kinetic energy at take-off within 6 % (the rest: the soft contacts, damping)."""
    for run in nominal_pair.values():
        budget = takeoff_budget_of_run(run, robot_of_run(run))
        assert budget is not None
        assert abs(budget.work_residual_j) < 0.06 * budget.takeoff_kinetic_energy_j
        assert budget.work_gravity_j < 0.0 < budget.work_legs_trunk_j
        # The ballistic apex matches the logged flight's highest CoM within 5 mm.
        flight = np.asarray(run.columns["phase"]) == "flight"
        logged = float(np.max(run.columns["com_z_m"][flight]))
        standing = float(run.metadata["com_height_standing_m"])
        assert budget.apex_m == pytest.approx(logged - standing, abs=5e-3)
        assert budget.apex_m == pytest.approx(budget.takeoff_height_m + budget.speed_height_m)
    nas = takeoff_budget_of_run(nominal_pair["NAS"], robot_of_run(nominal_pair["NAS"]))
    assert nas is not None and abs(nas.work_arms_j) < 0.05  # NAS holds the arms: no work


@pytest.mark.xdist_group(DEFAULT_JUMPS_GROUP)
def test_the_pairs_document_and_table_carry_the_difference(nominal_pair: dict[str, Run]) -> None:
    doc = takeoff_document(nominal_pair)
    for key, value in doc["difference"].items():
        assert value == pytest.approx(doc["AS"][key] - doc["NAS"][key])
    table = takeoff_table(doc, {"AS": {"energy_arms_j": 4.0}, "NAS": {"energy_arms_j": 1.0}})
    assert table.columns == ("term", "AS", "NAS", "AS - NAS")
    rows = {r[0]: r[1:] for r in table.rows}
    assert rows["apex above standing [m]"][2] == pytest.approx(doc["difference"]["apex_m"])
    assert rows["joint work |tau qd| over the jump, arms [J]"] == (4.0, 1.0, 3.0)
