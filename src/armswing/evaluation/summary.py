"""The metrics of one logged run, and of the AS-versus-NAS comparison.

Thin adapters: :func:`evaluate_run` cuts a :class:`~armswing.experiment.run_log.Run`
into phases and applies the pure functions of :mod:`armswing.evaluation.metrics`.
Every key of :attr:`ScenarioMetrics.values` carries its unit (``_m``, ``_s``,
``_m_per_s``, ``_j``, ``_n``, ``_nm``, ...). A value that cannot be computed is
``nan`` and :attr:`ScenarioMetrics.reasons` says why.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from armswing import __version__
from armswing.evaluation import metrics as m
from armswing.experiment.run_log import FEET, Run
from armswing.experiment.status import FELL, LABELS, NO_TAKEOFF, OK, status_of
from armswing.fslip.model import GRAVITY_M_S2

MetricValue = float | int | bool | dict[str, float]


@dataclass(frozen=True)
class EvaluationConfig:
    """Parameters of the evaluation, with the defaults used for the report.

    Attributes:
        rest_vx_m_per_s: Half-width of the rest band of the CoM vx [m/s].
        rest_vz_m_per_s: Half-width of the rest band of the CoM vz [m/s].
        rest_pitch_n_m_s: Half-width of the rest band of the pitch centroidal
            angular momentum [N m s].
        rest_vy_m_per_s: Half-width of the rest band of the CoM vy [m/s].
        rest_roll_n_m_s, rest_yaw_n_m_s: Half-widths of the rest bands of the roll (x) and
            yaw (z) centroidal angular momentum [N m s].
        dwell_s: How long each signal must stay in its band to count as at rest [s].
        contact_force_min_n: Normal force above which a foot counts as loaded for the
            friction ratio [N].
        joint_limit_margin_rad: A joint this close to a position limit counts as at it [rad].
    """

    rest_vx_m_per_s: float = 0.01
    rest_vz_m_per_s: float = 0.01
    rest_pitch_n_m_s: float = 0.05
    rest_vy_m_per_s: float = 0.01
    rest_roll_n_m_s: float = 0.05
    rest_yaw_n_m_s: float = 0.05
    dwell_s: float = 0.3
    contact_force_min_n: float = 5.0
    joint_limit_margin_rad: float = 0.01

    def thresholds(self) -> dict[str, float]:
        """Rest thresholds by signal name, every axis (:data:`REST_SIGNALS`)."""
        return {
            "vx": self.rest_vx_m_per_s,
            "vy": self.rest_vy_m_per_s,
            "vz": self.rest_vz_m_per_s,
            "roll": self.rest_roll_n_m_s,
            "pitch": self.rest_pitch_n_m_s,
            "yaw": self.rest_yaw_n_m_s,
        }

    def sagittal_thresholds(self) -> dict[str, float]:
        """Rest thresholds of the paper's signals (:data:`SAGITTAL_SIGNALS`)."""
        return {k: v for k, v in self.thresholds().items() if k in SAGITTAL_SIGNALS}


REST_COLUMNS = {
    "vx": "com_vx_m_per_s",
    "vy": "com_vy_m_per_s",
    "vz": "com_vz_m_per_s",
    "roll": "hg_roll_n_m_s",
    "pitch": "hg_pitch_n_m_s",
    "yaw": "hg_yaw_n_m_s",
}
"""The log column of each rest signal: the CoM velocity and the centroidal angular momentum,
every component (the run's rest, :func:`~armswing.experiment.run.at_rest`)."""
REST_SIGNALS = tuple(REST_COLUMNS)
SAGITTAL_SIGNALS = ("vx", "vz", "pitch")
"""The paper's rest signals (sec. V-B: "vx, vz, pitch moment reaching static")."""


@dataclass(frozen=True)
class ScenarioMetrics:
    """Every metric of one run.

    Attributes:
        scenario: ``"AS"`` or ``"NAS"``.
        values: Metric name (unit in the name) -> value; ``nan`` where not computable.
        reasons: Metric name -> why it is ``nan`` or what caveat applies.
    """

    scenario: str
    values: dict[str, MetricValue]
    reasons: dict[str, str] = field(default_factory=dict)
    status: str = OK
    """How the run ended (run.json ``result.status``, :mod:`armswing.experiment.status`)."""

    def get(self, key: str) -> float:
        """A scalar metric as a float (``nan`` if missing)."""
        value = self.values.get(key, math.nan)
        if isinstance(value, dict):
            raise KeyError(f"metric '{key}' is per joint, not a scalar")
        return float(value)


@dataclass(frozen=True)
class LandingWindow:
    """The landing phase as evaluated: from touch-down to rest (or the end of the log)."""

    touchdown_s: float
    end_s: float
    reached_rest: bool


def signals_for_rest(run: Run) -> dict[str, np.ndarray]:
    """The six signals whose rest defines the stabilization time: the CoM velocity (x, y,
    z) and the centroidal angular momentum (roll, pitch, yaw)."""
    return {name: run.column(column) for name, column in REST_COLUMNS.items()}


def sagittal_signals(run: Run) -> dict[str, np.ndarray]:
    """The paper's three rest signals (sec. V-B, Tables II and III): vx, vz, pitch."""
    return {name: run.column(REST_COLUMNS[name]) for name in SAGITTAL_SIGNALS}


def stabilization(run: Run, config: EvaluationConfig) -> m.StabilizationTime:
    """The stabilization time of a run, every axis at rest, from its touch-down on:
    ``max_s t_s`` over the six signals of :func:`signals_for_rest` (the run's rest)."""
    phases = m.phase_times_s(run.time_s, run.phase)
    return m.stabilization_time_s(
        run.time_s, signals_for_rest(run), config.thresholds(), phases.touchdown_s, config.dwell_s
    )


def stabilization_sagittal(run: Run, config: EvaluationConfig) -> m.StabilizationTime:
    """The paper's stabilization time (Table III): ``max(t_vx, t_vz, t_pitch)``."""
    phases = m.phase_times_s(run.time_s, run.phase)
    return m.stabilization_time_s(
        run.time_s,
        sagittal_signals(run),
        config.sagittal_thresholds(),
        phases.touchdown_s,
        config.dwell_s,
    )


def landing_window(run: Run, config: EvaluationConfig) -> LandingWindow:
    """Touch-down to rest; to the end of the log if the run never comes to rest."""
    phases = m.phase_times_s(run.time_s, run.phase)
    stab = stabilization(run, config)
    end = float(run.time_s[-1])
    if math.isfinite(stab.rest_time_s):
        return LandingWindow(phases.touchdown_s, stab.rest_time_s, True)
    return LandingWindow(phases.touchdown_s, end, False)


JUMP_WINDOWS = ("before_jump", "push_off", "flight", "landing", "after_rest")
"""The parts of a run the energy is split into (the jump: push-off, flight, landing)."""


def jump_windows(run: Run, config: EvaluationConfig) -> dict[str, np.ndarray]:
    """(n,) sample masks of :data:`JUMP_WINDOWS`.

    ``before_jump``: standing and crouch (phases ``stand``, ``crouch``); ``push_off``: phase
    ``jumping``; ``flight``; ``landing``: from touch-down to rest (the stabilization time's
    rest, or the end of the log if never at rest); ``after_rest``: from rest to the end.
    """
    t, phase = run.time_s, run.phase
    rest = stabilization(run, config).rest_time_s
    landing = phase == "landing"
    after = landing & (t >= rest) if math.isfinite(rest) else np.zeros(len(t), dtype=bool)
    return {
        "before_jump": (phase == "stand") | (phase == "crouch"),
        "push_off": phase == "jumping",
        "flight": phase == "flight",
        "landing": landing & ~after,
        "after_rest": after,
    }


def _mask(time_s: np.ndarray, start_s: float, end_s: float) -> np.ndarray:
    if not (math.isfinite(start_s) and math.isfinite(end_s)):
        return np.zeros(len(time_s), dtype=bool)
    return (time_s >= start_s) & (time_s <= end_s)


def evaluate_run(run: Run, config: EvaluationConfig | None = None) -> ScenarioMetrics:
    """All metrics of one run (paper sec. V: agility, stability, energy, and more).

    Args:
        run: A logged run.
        config: Thresholds and dwell time; defaults of :class:`EvaluationConfig`.
    """
    cfg = config or EvaluationConfig()
    t = run.time_s
    phase = run.phase
    values: dict[str, MetricValue] = {}
    reasons: dict[str, str] = {}
    ph = m.phase_times_s(t, phase)
    end_s = float(t[-1])
    values["duration_s"] = end_s - float(t[0])
    values["sample_rate_hz"] = 1.0 / float(np.median(np.diff(t)))
    values["jumping_onset_s"] = ph.jumping_s
    values["takeoff_time_s"] = ph.takeoff_s
    values["touchdown_time_s"] = ph.touchdown_s
    if not math.isfinite(ph.jumping_s):
        reasons["jumping_onset_s"] = "the log has no 'jumping' phase"
    if not math.isfinite(ph.takeoff_s):
        reasons["takeoff_time_s"] = "no flight phase: the robot never left the ground"
    if not math.isfinite(ph.touchdown_s):
        reasons["touchdown_time_s"] = "no landing phase in the log"
    has_flight = math.isfinite(ph.takeoff_s)
    has_landing = math.isfinite(ph.touchdown_s) and (
        not has_flight or ph.touchdown_s > ph.takeoff_s
    )

    # --- agility (sec. V-A, eq. 37)
    com_x = run.column("com_x_m")
    com_z = run.column("com_z_m")
    t_stance = ph.stance_duration_s
    t_flight = ph.flight_duration_s if has_flight and has_landing else math.nan
    values["stance_duration_s"] = t_stance
    values["flight_duration_s"] = t_flight
    if not math.isfinite(t_stance):
        reasons["stance_duration_s"] = "needs both a push-off ('jumping') and a take-off"
    if not math.isfinite(t_flight):
        reasons["flight_duration_s"] = (
            "no flight phase" if not has_flight else "no touch-down after take-off"
        )
    after_onset = t >= ph.jumping_s if math.isfinite(ph.jumping_s) else np.ones(len(t), bool)
    h = m.apex_height_m(com_z[after_onset], run.com_height_standing_m)
    values["reached_height_m"] = h
    t_apogee = math.nan
    if has_flight:
        flight_end = ph.touchdown_s if has_landing else end_s
        in_flight = _mask(t, ph.takeoff_s, flight_end)
        apex_idx = int(np.flatnonzero(in_flight)[np.argmax(com_z[in_flight])])
        t_apogee = float(t[apex_idx]) - ph.takeoff_s
    else:
        reasons["apogee_duration_s"] = "no flight phase"
    values["apogee_duration_s"] = t_apogee

    stab = stabilization(run, cfg)
    window = landing_window(run, cfg)
    i_rest = int(np.searchsorted(t, window.end_s, side="left")) if has_landing else len(t) - 1
    i_rest = min(i_rest, len(t) - 1)
    d = float(com_x[i_rest] - com_x[0])
    values["distance_m"] = d
    values["distance_end_of_log_m"] = float(com_x[-1] - com_x[0])
    if not window.reached_rest:
        reasons["distance_m"] = "the robot never comes to rest: measured to the end of the log"

    hdma = m.hdma_m_per_s(h, d, t_stance, t_flight)
    agility = m.vertical_jumping_agility_m_per_s(h, t_stance, t_apogee)
    values["hdma_m_per_s"] = hdma
    values["vertical_agility_m_per_s"] = agility
    if not math.isfinite(hdma):
        reasons["hdma_m_per_s"] = reasons.get("flight_duration_s") or reasons.get(
            "stance_duration_s", "t_stance or t_flight is not positive"
        )
    if not math.isfinite(agility):
        reasons["vertical_agility_m_per_s"] = reasons.get("apogee_duration_s") or reasons.get(
            "stance_duration_s", "t_stance is not positive"
        )

    # take-off velocity versus plan (eqs. 6-7)
    vx = run.column("com_vx_m_per_s")
    vz = run.column("com_vz_m_per_s")
    plan = dict(run.metadata.get("plan") or {})
    for axis, v, ref in (("vx", vx, "ref_com_vx_m_per_s"), ("vz", vz, "ref_com_vz_m_per_s")):
        key = f"takeoff_{axis}_m_per_s"
        plan_key = f"plan_takeoff_{axis}_m_per_s"
        if has_flight:
            i_to = int(np.searchsorted(t, ph.takeoff_s))
            achieved = float(v[i_to])
            planned = plan.get(f"takeoff_{axis}_m_per_s")
            if isinstance(planned, int | float):
                planned_value = float(planned)
            else:  # the reference at the last push-off sample
                planned_value = float(run.column(ref)[max(i_to - 1, 0)])
            values[key] = achieved
            values[plan_key] = planned_value
            values[f"takeoff_{axis}_error_m_per_s"] = achieved - planned_value
        else:
            for k in (key, plan_key, f"takeoff_{axis}_error_m_per_s"):
                values[k] = math.nan
                reasons[k] = "no take-off"

    # --- stability (sec. V-B, Tables II and III): every axis, and the paper's (sagittal)
    sagittal = stabilization_sagittal(run, cfg)
    values["stabilization_time_sagittal_s"] = sagittal.duration_s
    values["rest_time_sagittal_s"] = sagittal.rest_time_s
    if not math.isfinite(sagittal.duration_s):
        reasons["stabilization_time_sagittal_s"] = reasons["rest_time_sagittal_s"] = (
            "no touch-down"
            if not has_landing
            else (
                "never at rest: "
                + ", ".join(
                    k for k, v in sorted(sagittal.per_signal_s.items()) if not math.isfinite(v)
                )
                + " never settle within the log"
            )
        )
    values["stabilization_time_s"] = stab.duration_s
    for name, duration in stab.per_signal_s.items():
        values[f"stabilization_time_{name}_s"] = duration
        if not math.isfinite(duration):
            reasons[f"stabilization_time_{name}_s"] = (
                "no touch-down"
                if not has_landing
                else f"{name} never stays within its rest band for {cfg.dwell_s} s before the log ends"
            )
    values["rest_time_s"] = stab.rest_time_s
    if not math.isfinite(stab.duration_s):
        reasons["stabilization_time_s"] = (
            "no touch-down"
            if not has_landing
            else (
                "never at rest: "
                + ", ".join(k for k, v in sorted(stab.per_signal_s.items()) if not math.isfinite(v))
                + " never settle within the log"
            )
        )
        reasons["rest_time_s"] = reasons["stabilization_time_s"]
    landing = _mask(t, window.touchdown_s, window.end_s) if has_landing else np.zeros(len(t), bool)
    units = {"vx": ("m_per_s", "m"), "vz": ("m_per_s", "m"), "pitch": ("n_m_s", "n_m_s2")}
    for name, signal in sagittal_signals(run).items():
        sum_unit, int_unit = units[name]
        k_sum, k_int = f"tlse_{name}_sum_{sum_unit}", f"tlse_{name}_integral_{int_unit}"
        if has_landing:
            values[k_sum] = m.tlse_sum(signal[landing])
            values[k_int] = m.tlse_integral(t[landing], signal[landing])
            if not window.reached_rest:
                reasons[k_sum] = reasons[k_int] = "never at rest: summed to the end of the log"
        else:
            values[k_sum] = values[k_int] = math.nan
            reasons[k_sum] = reasons[k_int] = "no landing phase"
    values["landing_window_s"] = window.end_s - window.touchdown_s if has_landing else math.nan

    # --- energy (sec. V-C, Fig. 12): the jump is push-off + flight + landing (to rest)
    joints = run.joint_names
    tau = run.joint_matrix("tau_", "_nm", joints)
    qd = run.joint_matrix("qd_", "_rad_s", joints)
    windows = jump_windows(run, cfg)
    arms = set(run.arm_joints)
    arm_cols = [i for i, j in enumerate(joints) if j in arms]
    legs = [i for i, j in enumerate(joints) if j not in arms]
    in_jump = windows["push_off"] | windows["flight"] | windows["landing"]
    work = m.absolute_joint_work_j(t, tau, qd, in_jump)
    per_joint = {j: float(w) for j, w in zip(joints, work, strict=True)}
    values["energy_per_joint_j"] = per_joint
    values["energy_total_j"] = float(np.sum(work))
    values["energy_arms_j"] = float(np.sum(work[arm_cols]))
    values["energy_legs_trunk_j"] = float(np.sum(work[legs]))
    values["energy_positive_total_j"] = float(np.sum(m.positive_joint_work_j(t, tau, qd, in_jump)))
    by_phase: dict[str, float] = {}
    positive_by_phase: dict[str, float] = {}
    for name, mask in windows.items():
        by_phase[name] = float(np.sum(m.absolute_joint_work_j(t, tau, qd, mask)))
        positive_by_phase[name] = float(np.sum(m.positive_joint_work_j(t, tau, qd, mask)))
        for limb, cols in (("arms", arm_cols), ("legs_trunk", legs)):
            values[f"energy_{limb}_{name}_j"] = float(
                np.sum(m.absolute_joint_work_j(t, tau[:, cols], qd[:, cols], mask))
            )
    values["energy_by_phase_j"] = by_phase
    values["energy_positive_by_phase_j"] = positive_by_phase
    values["energy_before_jump_j"] = by_phase["before_jump"]
    if not windows["landing"].any():
        reasons["energy_total_j"] = "no landing phase: the jump's work is push-off and flight"
    jumping = windows["push_off"]
    values["energy_legs_trunk_jumping_j"] = values["energy_legs_trunk_push_off_j"]
    lower_power = m.limb_power_w(tau[:, legs], qd[:, legs])
    values["peak_lower_limb_power_w"] = (
        m.peak_abs(lower_power[jumping]) if jumping.any() else (math.nan)
    )
    if not jumping.any():
        reasons["peak_lower_limb_power_w"] = "the log has no 'jumping' phase"

    # --- what separates AS from NAS beyond the paper's measures
    plan = run.metadata.get("plan") or {}
    planned_landing = plan.get("landing_duration_s")
    if isinstance(planned_landing, int | float) and has_landing:
        values["planned_landing_end_s"] = ph.touchdown_s + float(planned_landing)
        values["settling_time_past_plan_s"] = m.settling_past_s(
            stab.rest_time_s, ph.touchdown_s + float(planned_landing)
        )
        if not math.isfinite(stab.rest_time_s):
            reasons["settling_time_past_plan_s"] = reasons["stabilization_time_s"]
    else:
        values["planned_landing_end_s"] = values["settling_time_past_plan_s"] = math.nan
        why = "no landing phase" if not has_landing else "run.json has no planned landing duration"
        reasons["planned_landing_end_s"] = reasons["settling_time_past_plan_s"] = why
    limits = run.metadata.get("joint_limits_rad")
    q = run.joint_matrix("q_", "_rad", joints)
    after_onset_mask = (
        windows["push_off"] | windows["flight"] | windows["landing"] | windows["after_rest"]
    )
    if isinstance(limits, dict) and all(j in limits for j in joints):
        lower = np.array([limits[j][0] for j in joints])
        upper = np.array([limits[j][1] for j in joints])
        values["time_at_joint_limits_s"] = m.time_at_joint_limits_s(
            t, q, lower, upper, cfg.joint_limit_margin_rad, after_onset_mask
        )
    else:
        values["time_at_joint_limits_s"] = math.nan
        reasons["time_at_joint_limits_s"] = "run.json has no joint limits"
    knees = [i for i, j in enumerate(joints) if "knee" in j]
    landing_rows = windows["landing"]
    if knees and landing_rows.any():
        values["min_knee_angle_landing_rad"] = float(np.min(np.abs(q[landing_rows][:, knees])))
    else:
        values["min_knee_angle_landing_rad"] = math.nan
        reasons["min_knee_angle_landing_rad"] = (
            "no joint named '*knee*'" if not knees else "no landing phase"
        )
    values["qp_release_ticks"] = int(np.sum(run.column("qp_status") == "released"))

    # --- torques, forces, contact
    values["peak_torque_per_joint_nm"] = {j: m.peak_abs(tau[:, i]) for i, j in enumerate(joints)}
    values["peak_torque_nm"] = m.peak_abs(tau)
    tau_cmd = run.joint_matrix("tau_cmd_", "_nm", joints)
    values["peak_torque_cmd_minus_applied_nm"] = m.peak_abs(tau_cmd - tau)
    weight_n = run.mass_kg * GRAVITY_M_S2
    fz_total = np.zeros(len(t))
    peak_ratio = 0.0
    slip_stance, slip_landing = 0.0, 0.0
    before_takeoff = t < ph.takeoff_s if has_flight else np.ones(len(t), bool)
    after_touchdown = t >= ph.touchdown_s if has_landing else np.zeros(len(t), bool)
    for foot in FEET:
        grf = np.stack([run.column(f"grf_{foot}_{a}_n") for a in "xyz"], axis=1)
        fz_total += np.nan_to_num(grf[:, 2])
        values[f"peak_grf_{foot}_z_n"] = m.peak_abs(np.maximum(grf[:, 2], 0.0))
        ratio = m.friction_ratio(grf, cfg.contact_force_min_n)
        if np.any(np.isfinite(ratio)):
            peak_ratio = max(peak_ratio, float(np.nanmax(ratio)))
        xy = np.stack([run.column(f"foot_{foot}_x_m"), run.column(f"foot_{foot}_y_m")], axis=1)
        contact = run.column(f"contact_{foot}")
        slip_stance = max(slip_stance, m.foot_slip_m(xy, contact & before_takeoff))
        slip_landing = max(slip_landing, m.foot_slip_m(xy, contact & after_touchdown))
    values["peak_grf_total_z_n"] = float(np.max(fz_total))
    values["peak_grf_total_z_per_weight"] = float(np.max(fz_total)) / weight_n
    landing_rows = windows["landing"]
    values["peak_grf_landing_per_weight"] = (
        float(np.max(fz_total[landing_rows])) / weight_n if landing_rows.any() else math.nan
    )
    if not landing_rows.any():
        reasons["peak_grf_landing_per_weight"] = "no landing phase"
    values["peak_friction_ratio"] = peak_ratio
    values["foot_slip_stance_m"] = slip_stance
    values["foot_slip_landing_m"] = slip_landing

    # --- controller health
    status = run.column("qp_status")
    values["qp_failure_ticks"] = int(np.sum((status != "ok") & (status != "released")))
    values["fallback_ticks"] = int(np.sum(run.column("fallback")))
    values["fell"] = bool(run.result.get("fell", False))
    return ScenarioMetrics(
        scenario=run.scenario, values=values, reasons=reasons, status=status_of(run.result)
    )


# --------------------------------------------------------------------------- metrics.json


def _relative(a: MetricValue, b: MetricValue) -> MetricValue | None:
    if isinstance(a, dict) and isinstance(b, dict):
        return {k: float(m.relative_change(a[k], b[k])) for k in sorted(set(a) & set(b))}
    if isinstance(a, bool) or isinstance(b, bool) or isinstance(a, dict) or isinstance(b, dict):
        return None
    return m.relative_change(float(a), float(b))


def relative_changes(
    as_metrics: ScenarioMetrics, nas_metrics: ScenarioMetrics
) -> dict[str, MetricValue]:
    """(AS - NAS) / |NAS| for every numeric metric both runs have (``nan`` if NAS is 0).

    Empty when either run failed (:func:`failed`): no change is computed from a failed run.
    """
    out: dict[str, MetricValue] = {}
    if failed(as_metrics) or failed(nas_metrics):
        return out
    for key in sorted(set(as_metrics.values) & set(nas_metrics.values)):
        change = _relative(as_metrics.values[key], nas_metrics.values[key])
        if change is not None:
            out[key] = change
    return out


def _clean(value: Any) -> Any:
    """JSON-ready: floats rounded to 10 significant digits, nan/inf as null, keys sorted."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, int):
        return value
    if isinstance(value, float | np.floating):
        x = float(value)
        return float(f"{x:.10g}") if math.isfinite(x) else None
    if isinstance(value, Mapping):
        return {str(k): _clean(value[k]) for k in sorted(value)}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    raise TypeError(f"cannot write {type(value).__name__} to metrics.json")


def failed(result: ScenarioMetrics) -> bool:
    """Whether the run failed (a result not to compare): its status is not ``ok`` (fell, no
    take-off, not at rest, off target), or its log shows a fall or no take-off."""
    return failure_label(result) is not None


fell = failed
"""The former name of :func:`failed` (it covered a fall and no take-off only)."""


def failure_label(result: ScenarioMetrics) -> str | None:
    """How a failed run ended, in words (``"fell"``, ``"no take-off"``, ``"not at rest"``,
    ``"off target"``); None for a run that did not fail."""
    if result.status != OK:
        return LABELS.get(result.status, result.status)
    if result.values.get("fell"):
        return LABELS[FELL]
    if not math.isfinite(result.get("takeoff_time_s")):
        return LABELS[NO_TAKEOFF]
    return None


def pair_document(results: Mapping[str, ScenarioMetrics]) -> dict[str, Any]:
    """One AS/NAS pair: each scenario's metrics, ``change`` (AS vs NAS), ``reasons``, ``failed``."""
    doc: dict[str, Any] = {scenario: result.values for scenario, result in results.items()}
    doc["reasons"] = {s: r.reasons for s, r in results.items()}
    doc["failed"] = sorted(s for s, r in results.items() if failed(r))
    doc["status"] = {s: r.status for s, r in results.items()}
    if "AS" in results and "NAS" in results:
        doc["change"] = relative_changes(results["AS"], results["NAS"])
    return doc


def metrics_document(
    profiles: Mapping[str, Mapping[str, ScenarioMetrics]],
    config: EvaluationConfig,
    ablation: Mapping[str, Mapping[str, ScenarioMetrics]] | None = None,
) -> dict[str, Any]:
    """The content of ``metrics.json``.

    ``{"profiles": {profile: {"AS": {...}, "NAS": {...}, "change": {...}, "reasons": ...,
    "failed": [...]}}, "ablation": {switch: {...}}}``, ``change`` being (AS - NAS) / |NAS|
    per metric (empty when a run fell).
    """
    doc: dict[str, Any] = {
        "armswing_version": __version__,
        "evaluation_config": asdict(config),
        "nan_is_written_as": "null",
        "profiles": {name: pair_document(results) for name, results in profiles.items()},
    }
    if ablation:
        doc["ablation"] = {name: pair_document(results) for name, results in ablation.items()}
    return doc


def metrics_json_text(
    profiles: Mapping[str, Mapping[str, ScenarioMetrics]],
    config: EvaluationConfig,
    ablation: Mapping[str, Mapping[str, ScenarioMetrics]] | None = None,
) -> str:
    """``metrics.json`` as text: sorted keys, fixed float formatting, so it is reproducible."""
    document = metrics_document(profiles, config, ablation)
    return json.dumps(_clean(document), indent=2, sort_keys=True) + "\n"
