"""Run directories (load, validate) and the metrics of synthetic runs with known answers."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from armswing.errors import ArmswingError
from armswing.evaluation import (
    EvaluationConfig,
    RunLogError,
    SyntheticJump,
    evaluate_run,
    load_run,
    make_synthetic_run,
    write_run,
    write_synthetic_run,
)
from armswing.experiment.run_log import Run, required_columns
from armswing.fslip.model import GRAVITY_M_S2


def test_a_synthetic_run_round_trips_through_its_directory(tmp_path: Path) -> None:
    run = make_synthetic_run(SyntheticJump(scenario="NAS"))
    loaded = write_synthetic_run(tmp_path / "NAS", SyntheticJump(scenario="NAS"))
    assert loaded.scenario == "NAS"
    assert set(loaded.columns) == set(required_columns(run.joint_names))
    for name, values in run.columns.items():
        np.testing.assert_array_equal(loaded.columns[name], values)
    assert loaded.metadata == json.loads(json.dumps(run.metadata))


def test_load_run_names_a_missing_directory(tmp_path: Path) -> None:
    with pytest.raises(RunLogError, match=r"no such run directory; run 'armswing jump'"):
        load_run(tmp_path / "nope")


def test_load_run_names_a_missing_file(tmp_path: Path) -> None:
    write_run(make_synthetic_run(), tmp_path)
    (tmp_path / "run.json").unlink()
    with pytest.raises(RunLogError, match=r"missing run.json; a run directory holds log.parquet"):
        load_run(tmp_path)


def test_load_run_names_malformed_json_and_keys(tmp_path: Path) -> None:
    write_run(make_synthetic_run(), tmp_path)
    (tmp_path / "run.json").write_text("{not json")
    with pytest.raises(RunLogError, match=r"run.json: not valid JSON"):
        load_run(tmp_path)
    meta = dict(make_synthetic_run().metadata)
    del meta["mass_kg"]
    (tmp_path / "run.json").write_text(json.dumps(meta))
    with pytest.raises(RunLogError, match=r"run.json has no key 'mass_kg'"):
        load_run(tmp_path)
    meta["mass_kg"] = 30.0
    meta["scenario"] = "XS"
    (tmp_path / "run.json").write_text(json.dumps(meta))
    with pytest.raises(RunLogError, match=r"scenario is 'XS'; expected one of \('AS', 'NAS'\)"):
        load_run(tmp_path)


def test_load_run_names_a_missing_column(tmp_path: Path) -> None:
    run = make_synthetic_run()
    columns = dict(run.columns)
    del columns["hg_pitch_n_m_s"]
    write_run(Run(columns=columns, metadata=run.metadata), tmp_path)
    with pytest.raises(RunLogError, match=r"log.parquet lacks 1 column\(s\): hg_pitch_n_m_s"):
        load_run(tmp_path)


def test_load_run_rejects_an_unknown_phase_and_a_non_parquet_log(tmp_path: Path) -> None:
    run = make_synthetic_run()
    columns = dict(run.columns)
    phase = columns["phase"].copy()
    phase[3] = "hover"
    columns["phase"] = phase
    write_run(Run(columns=columns, metadata=run.metadata), tmp_path)
    with pytest.raises(RunLogError, match=r"'phase' has unknown value\(s\) \['hover'\]"):
        load_run(tmp_path)
    (tmp_path / "log.parquet").write_text("not parquet")
    with pytest.raises(RunLogError, match=r"log.parquet: not a readable Parquet file"):
        load_run(tmp_path)
    assert issubclass(RunLogError, ArmswingError)


def test_run_column_names_the_missing_column() -> None:
    run = make_synthetic_run()
    with pytest.raises(RunLogError, match=r"in-memory run: the log has no column 'nope'"):
        run.column("nope")


JUMP = SyntheticJump(scenario="AS", stance_s=0.3, flight_s=0.32, takeoff_vx_m_per_s=0.25)


def test_metrics_of_a_synthetic_jump_match_its_closed_form() -> None:
    p = JUMP.quantized()
    run = make_synthetic_run(JUMP)
    result = evaluate_run(run)
    v = result.values
    assert v["stance_duration_s"] == pytest.approx(p.stance_s, abs=1e-9)
    assert v["flight_duration_s"] == pytest.approx(p.flight_s, abs=1e-9)
    assert v["apogee_duration_s"] == pytest.approx(p.flight_s / 2, abs=1e-3)
    assert v["reached_height_m"] == pytest.approx(p.apex_height_m, abs=1e-4)
    assert v["takeoff_vz_m_per_s"] == pytest.approx(GRAVITY_M_S2 * p.flight_s / 2)
    # at rest: the envelope exp(-sigma t) of vz (the largest signal) reaches the band
    cfg = EvaluationConfig()
    t_rest_bound = math.log(p.takeoff_vz_m_per_s / cfg.rest_vz_m_per_s) / p.decay_per_s
    assert 0.0 < float(v["stabilization_time_s"]) <= t_rest_bound + 1e-3
    assert float(v["stabilization_time_s"]) > t_rest_bound - 2 * math.pi / p.omega_rad_s
    d_exact = p.start_to_touchdown_x_m + p.landing_x_travel_m(float(v["stabilization_time_s"]))
    assert v["distance_m"] == pytest.approx(d_exact, abs=1e-4)
    h_exact = p.apex_height_m
    hdma = math.hypot(h_exact, d_exact) / (p.stance_s + p.flight_s)
    assert v["hdma_m_per_s"] == pytest.approx(hdma, rel=1e-3)
    assert v["vertical_agility_m_per_s"] == pytest.approx(
        h_exact / (p.stance_s + p.flight_s / 2), rel=5e-3
    )
    # the jump's work: constant torque and speed from the onset of the push-off to rest
    # (to the first sample at or after rest: its interval starts before rest)
    t = run.time_s
    jump_s = float(t[np.searchsorted(t, float(v["rest_time_s"]))]) - float(v["jumping_onset_s"])
    legs_power = len(p.leg_joints) * p.leg_torque_nm * p.leg_speed_rad_s
    arms_power = len(p.arm_joints) * p.arm_torque_nm * p.arm_speed_rad_s
    assert v["energy_legs_trunk_j"] == pytest.approx(legs_power * jump_s, rel=1e-9)
    assert v["energy_arms_j"] == pytest.approx(arms_power * jump_s, rel=1e-9)
    assert v["energy_total_j"] == pytest.approx((legs_power + arms_power) * jump_s, rel=1e-9)
    # the measures beyond the paper's, in closed form
    rest, touchdown = float(v["rest_time_s"]), float(v["touchdown_time_s"])
    assert v["settling_time_past_plan_s"] == pytest.approx(
        rest - (touchdown + p.planned_landing_s), abs=1e-12
    )
    assert v["time_at_joint_limits_s"] == 0.0  # the limits are +-100 rad
    assert v["fallback_ticks"] == 0 and v["qp_release_ticks"] == 0
    by_phase = v["energy_by_phase_j"]
    assert isinstance(by_phase, dict)
    duration = float(v["duration_s"])  # the phases of the energy split cover the whole run
    assert sum(by_phase.values()) == pytest.approx((legs_power + arms_power) * duration, rel=1e-9)
    assert v["peak_torque_nm"] == pytest.approx(max(p.leg_torque_nm, p.arm_torque_nm))
    assert v["sample_rate_hz"] == pytest.approx(1000.0)
    assert result.reasons == {}


def test_tlse_of_a_synthetic_landing_matches_the_integral_of_its_oscillation() -> None:
    p = JUMP.quantized()
    v = evaluate_run(make_synthetic_run(JUMP)).values
    window = float(v["landing_window_s"])
    s, w = p.decay_per_s, p.omega_rad_s
    # |e^{-st} sin(wt)| over the window, integrated numerically on a fine grid (closed form
    # of the integrand; the log is sampled at 1 kHz)
    tt = np.linspace(0.0, window, 200001)
    pitch_exact = p.pitch_amplitude_n_m_s * np.trapezoid(
        np.abs(np.exp(-s * tt) * np.sin(w * tt)), tt
    )
    assert v["tlse_pitch_integral_n_m_s2"] == pytest.approx(pitch_exact, rel=2e-3)
    assert v["tlse_pitch_sum_n_m_s"] == pytest.approx(pitch_exact * 1000.0, rel=2e-3)


def test_a_jump_without_flight_gives_nan_with_reasons_not_a_crash() -> None:
    result = evaluate_run(make_synthetic_run(replace(JUMP, flight_s=0.0)))
    v, why = result.values, result.reasons
    assert math.isnan(float(v["hdma_m_per_s"]))
    assert why["hdma_m_per_s"] == "no flight phase"
    assert math.isnan(float(v["flight_duration_s"])) and math.isnan(float(v["takeoff_vx_m_per_s"]))
    assert why["takeoff_vx_m_per_s"] == "no take-off"
    assert why["apogee_duration_s"] == "no flight phase"
    assert float(v["energy_total_j"]) > 0.0  # the rest is still evaluated


def test_a_run_never_at_rest_gives_nan_stabilization_with_a_reason() -> None:
    result = evaluate_run(make_synthetic_run(replace(JUMP, decay_per_s=0.0)))
    v, why = result.values, result.reasons
    assert math.isnan(float(v["stabilization_time_s"]))
    assert why["stabilization_time_s"] == "never at rest: pitch, vx, vz never settle within the log"
    assert "measured to the end of the log" in why["distance_m"]
    assert float(v["distance_m"]) == pytest.approx(float(v["distance_end_of_log_m"]))
    assert math.isfinite(float(v["hdma_m_per_s"]))
    assert "summed to the end of the log" in why["tlse_vx_sum_m_per_s"]


def test_a_run_that_never_takes_off_or_lands() -> None:
    run = make_synthetic_run(JUMP)
    columns = dict(run.columns)
    phase = columns["phase"].copy()
    phase[phase != "stand"] = "jumping"
    columns["phase"] = phase
    result = evaluate_run(Run(columns=columns, metadata=run.metadata))
    assert math.isnan(float(result.values["stabilization_time_s"]))
    assert result.reasons["stabilization_time_s"] == "no touch-down"
    assert math.isnan(float(result.values["tlse_vz_sum_m_per_s"]))


def test_take_off_velocity_is_compared_with_the_plan() -> None:
    run = make_synthetic_run(replace(JUMP, plan_takeoff_vx_m_per_s=0.3))
    v = evaluate_run(run).values
    assert v["plan_takeoff_vx_m_per_s"] == pytest.approx(0.3)
    assert v["takeoff_vx_error_m_per_s"] == pytest.approx(JUMP.takeoff_vx_m_per_s - 0.3)


def test_foot_slip_during_the_push_off() -> None:
    v = evaluate_run(make_synthetic_run(replace(JUMP, stance_slip_m=0.006))).values
    assert v["foot_slip_stance_m"] == pytest.approx(0.006, abs=1e-4)
    assert v["foot_slip_landing_m"] == pytest.approx(0.0)


def test_every_phase_and_limb_has_its_own_work_in_closed_form() -> None:
    """Distinct constant |tau qd| per phase and per limb: a mislabelled sum cannot pass.

    The work of a part is its power times its intervals (an interval belongs to the part of
    its first sample; the last interval of a part averages the two parts' powers).
    """
    jump = replace(
        JUMP, leg_phase_scale=(1.0, 2.0, 3.0, 4.0, 5.0), arm_phase_scale=(0.5, 1.5, 2.5, 3.5, 4.5)
    )
    run = make_synthetic_run(jump)
    v = evaluate_run(run).values
    p = jump.quantized()
    t = run.time_s
    labels = ("stand", "crouch", "jumping", "flight", "landing")
    limbs = {
        "legs_trunk": len(p.leg_joints) * p.leg_torque_nm * p.leg_speed_rad_s,
        "arms": len(p.arm_joints) * p.arm_torque_nm * p.arm_speed_rad_s,
    }
    scales = {"legs_trunk": p.leg_phase_scale, "arms": p.arm_phase_scale}
    i_rest = int(np.searchsorted(t, float(v["rest_time_s"])))
    starts = [int(np.flatnonzero(run.phase == name)[0]) for name in labels]
    # parts: (first sample, first sample of the next part, phase index of the power)
    parts = {
        "before_jump": [(starts[0], starts[1], 0), (starts[1], starts[2], 1)],
        "push_off": [(starts[2], starts[3], 2)],
        "flight": [(starts[3], starts[4], 3)],
        "landing": [(starts[4], i_rest, 4)],
        "after_rest": [(i_rest, len(t) - 1, 4)],
    }
    dt = p.dt_s
    for limb, power in limbs.items():
        scale = scales[limb]
        total = 0.0
        for part, pieces in parts.items():
            expected = 0.0
            for first, stop, k in pieces:
                nxt = k + 1 if (stop < len(t) and stop in starts) else k
                if stop == len(t) - 1:  # the last part ends at the last sample
                    expected += power * scale[k] * (stop - first) * dt
                else:
                    expected += power * scale[k] * (stop - first - 1) * dt
                    expected += 0.5 * power * (scale[k] + scale[nxt]) * dt
            assert v[f"energy_{limb}_{part}_j"] == pytest.approx(expected, rel=1e-9), (limb, part)
            total += expected if part in ("push_off", "flight", "landing") else 0.0
        assert v[f"energy_{limb}_j"] == pytest.approx(total, rel=1e-9), limb
    assert v["energy_before_jump_j"] == pytest.approx(
        v["energy_legs_trunk_before_jump_j"] + v["energy_arms_before_jump_j"], rel=1e-12
    )


def test_landing_knee_angle_and_peak_force_in_closed_form() -> None:
    """The smallest knee angle and the peak normal force after touch-down, from the
    synthetic jump's analytic signals (not from its log)."""
    run = make_synthetic_run(JUMP)
    v = evaluate_run(run).values
    p = JUMP.quantized()
    touchdown, rest = float(v["touchdown_time_s"]), float(v["rest_time_s"])
    # knees: q = integral of leg_speed * sign(sin(2 pi f t + 0.5)), sampled finely here
    fine = np.linspace(0.0, rest, 2_000_001)
    sign = np.where(np.sin(2.0 * math.pi * p.joint_switch_hz * fine + 0.5) >= 0.0, 1.0, -1.0)
    q = np.concatenate(([0.0], np.cumsum(p.leg_speed_rad_s * sign[1:] * np.diff(fine))))
    landing = fine >= touchdown
    assert v["min_knee_angle_landing_rad"] == pytest.approx(np.abs(q[landing]).min(), abs=3e-3)
    # normal force: m (g + az), az of vz = -vz0 exp(-s t) cos(w t) after touch-down
    s, w, vz0 = p.decay_per_s, p.omega_rad_s, p.takeoff_vz_m_per_s
    tl = np.linspace(0.0, rest - touchdown, 200_001)
    az = vz0 * np.exp(-s * tl) * (s * np.cos(w * tl) + w * np.sin(w * tl))
    expected = 1.0 + az.max() / GRAVITY_M_S2
    assert v["peak_grf_landing_per_weight"] == pytest.approx(expected, rel=1e-2)
