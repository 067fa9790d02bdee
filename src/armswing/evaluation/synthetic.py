"""Synthetic jump runs whose metrics are known in closed form, for tests and demos.

A synthetic run is not a simulation: its CoM follows a prescribed profile (cosine
crouch, constant-acceleration push-off, ballistic flight, exponentially decaying
oscillation after touch-down), its joints move at constant speed magnitude under
constant torque, and it is written in the exact log format of a real run
(:mod:`armswing.experiment.run_log`). Its reference answers are in
:class:`SyntheticJump`:

* t_stance = ``stance_s``, t_flight = ``flight_s``, t_apogee = ``flight_s / 2``;
* take-off vz = g t_flight / 2, and the CoM apex above standing is
  ``vz * stance_s / 2 - crouch_depth_m + vz^2 / (2 g)``;
* after touch-down vx, vz = v_td exp(-sigma t) cos(omega t) and the pitch momentum
  P0 exp(-sigma t) sin(omega t);
* the absolute work of joint j is |tau_j| |qd_j| times the log's duration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from armswing import __version__
from armswing.errors import ArmswingError
from armswing.experiment.run_log import FEET, PHASES, SCENARIOS, Run, write_run
from armswing.fslip.model import GRAVITY_M_S2

#: Joints of the synthetic sagittal biped: (legs and trunk, arms, swing joints).
SYNTHETIC_LEG_JOINTS: tuple[str, ...] = (
    "left_hip_pitch",
    "left_knee",
    "left_ankle_pitch",
    "right_hip_pitch",
    "right_knee",
    "right_ankle_pitch",
)
SYNTHETIC_ARM_JOINTS: tuple[str, ...] = (
    "left_shoulder_pitch",
    "left_elbow_pitch",
    "right_shoulder_pitch",
    "right_elbow_pitch",
)
SYNTHETIC_SWING_JOINTS: tuple[str, ...] = ("left_shoulder_pitch", "right_shoulder_pitch")


@dataclass(frozen=True)
class SyntheticJump:
    """Parameters (and hence reference answers) of a synthetic jump.

    Durations are rounded to whole samples by :func:`make_synthetic_run`; use
    :meth:`quantized` to get the values the log really has.

    Attributes:
        scenario: ``"AS"`` or ``"NAS"``.
        dt_s: Sample period [s] (1 kHz like the controller).
        stand_s: Standing still before the crouch [s].
        crouch_s: Crouch duration [s]; the CoM goes down by ``crouch_depth_m``.
        crouch_depth_m: CoM drop during the crouch [m].
        stance_s: Push-off duration t_stance [s] (constant CoM acceleration).
        flight_s: Flight duration t_flight [s]; ``0`` gives a jump without flight.
        takeoff_vx_m_per_s: Horizontal CoM speed at take-off [m/s].
        landing_s: Log duration after touch-down [s].
        decay_per_s: sigma of the landing oscillation [1/s]; ``0`` never comes to rest.
        omega_rad_s: omega of the landing oscillation [rad/s].
        pitch_amplitude_n_m_s: P0 of the pitch momentum after touch-down [N m s].
        standing_com_z_m: Standing CoM height [m].
        mass_kg: Total mass [kg].
        leg_torque_nm: |tau| of every leg joint [N m].
        leg_speed_rad_s: |qd| of every leg joint [rad/s].
        arm_torque_nm: |tau| of every arm joint [N m].
        arm_speed_rad_s: |qd| of every arm joint [rad/s] (0: arms held still).
        joint_switch_hz: Frequency at which joint speeds change sign [Hz].
        stance_slip_m: Drift of each foot along x during the push-off [m].
        plan_takeoff_vx_m_per_s: Planned take-off vx [m/s] (``nan``: as achieved).
        plan_takeoff_vz_m_per_s: Planned take-off vz [m/s] (``nan``: as achieved).
        planned_landing_s: The plan's landing duration written to run.json [s].
        joint_limit_rad: Every joint's position limits are +-this [rad] in run.json.
        leg_phase_scale: Factor on the legs' |tau| in each phase (stand, crouch, jumping,
            flight, landing), so that every phase's work has its own closed form.
        arm_phase_scale: The same for the arms.
        leg_joints: Names of the legs+trunk joints.
        arm_joints: Names of the arm joints.
        swing_joints: Names of the swing (flywheel) joints, a subset of ``arm_joints``.
    """

    scenario: str = "AS"
    dt_s: float = 0.001
    stand_s: float = 0.2
    crouch_s: float = 0.3
    crouch_depth_m: float = 0.08
    stance_s: float = 0.3
    flight_s: float = 0.36
    takeoff_vx_m_per_s: float = 0.3
    landing_s: float = 4.0
    decay_per_s: float = 3.0
    omega_rad_s: float = 12.0
    pitch_amplitude_n_m_s: float = 2.0
    standing_com_z_m: float = 0.75
    mass_kg: float = 30.0
    leg_torque_nm: float = 20.0
    leg_speed_rad_s: float = 1.5
    arm_torque_nm: float = 4.0
    arm_speed_rad_s: float = 3.0
    joint_switch_hz: float = 1.0
    stance_slip_m: float = 0.0
    plan_takeoff_vx_m_per_s: float = math.nan
    plan_takeoff_vz_m_per_s: float = math.nan
    planned_landing_s: float = 0.5
    joint_limit_rad: float = 100.0
    leg_phase_scale: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0, 1.0)
    arm_phase_scale: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0, 1.0)
    leg_joints: tuple[str, ...] = SYNTHETIC_LEG_JOINTS
    arm_joints: tuple[str, ...] = SYNTHETIC_ARM_JOINTS
    swing_joints: tuple[str, ...] = field(default=SYNTHETIC_SWING_JOINTS)

    def _samples(self, duration_s: float) -> int:
        return round(duration_s / self.dt_s)

    def quantized(self) -> SyntheticJump:
        """These parameters with every duration rounded to whole samples."""
        from dataclasses import replace

        def q(x: float) -> float:
            return self._samples(x) * self.dt_s

        return replace(
            self,
            stand_s=q(self.stand_s),
            crouch_s=q(self.crouch_s),
            stance_s=q(self.stance_s),
            flight_s=q(self.flight_s),
            landing_s=q(self.landing_s),
        )

    @property
    def takeoff_vz_m_per_s(self) -> float:
        """vz at take-off that gives ``flight_s`` of ballistic flight back to take-off height."""
        return GRAVITY_M_S2 * self.flight_s / 2.0

    @property
    def apex_height_m(self) -> float:
        """CoM apex above the standing CoM height [m]."""
        vz = self.takeoff_vz_m_per_s
        return vz * self.stance_s / 2.0 - self.crouch_depth_m + vz * vz / (2.0 * GRAVITY_M_S2)

    @property
    def start_to_touchdown_x_m(self) -> float:
        """CoM x travelled from the start of the log to touch-down [m]."""
        vx = self.takeoff_vx_m_per_s
        return vx * self.stance_s / 2.0 + vx * self.flight_s

    def landing_x_travel_m(self, duration_s: float) -> float:
        """CoM x travelled from touch-down during ``duration_s`` of landing [m] (closed form)."""
        a, s, w, t = self.takeoff_vx_m_per_s, self.decay_per_s, self.omega_rad_s, duration_s
        return (
            a
            * (s + math.exp(-s * t) * (w * math.sin(w * t) - s * math.cos(w * t)))
            / (s * s + w * w)
        )


def make_synthetic_run(jump: SyntheticJump | None = None) -> Run:
    """A synthetic run in the log format of a real one (see the module docstring)."""
    p = (jump or SyntheticJump()).quantized()
    if p.scenario not in SCENARIOS:
        raise ArmswingError(f"synthetic run: scenario {p.scenario!r}; expected one of {SCENARIOS}")
    if not set(p.swing_joints) <= set(p.arm_joints):
        raise ArmswingError("synthetic run: swing_joints must be a subset of arm_joints")
    g = GRAVITY_M_S2
    dt = p.dt_s
    counts = [p._samples(d) for d in (p.stand_s, p.crouch_s, p.stance_s, p.flight_s, p.landing_s)]
    n_stand, n_crouch, n_stance, n_flight, n_landing = counts
    n = sum(counts)
    time = np.arange(n) * dt
    phase = np.repeat(np.asarray(PHASES, dtype=object), counts)
    b_crouch = n_stand
    b_jump = b_crouch + n_crouch
    b_flight = b_jump + n_stance
    b_land = b_flight + n_flight

    vz_to = p.takeoff_vz_m_per_s
    vx_to = p.takeoff_vx_m_per_s
    vx = np.zeros(n)
    vz = np.zeros(n)
    pitch = np.zeros(n)
    # crouch: z goes down by crouch_depth with a raised-cosine speed profile
    tc = time[b_crouch:b_jump] - time[b_crouch]
    if n_crouch:
        vz[b_crouch:b_jump] = (
            -p.crouch_depth_m * (math.pi / (2.0 * p.crouch_s)) * np.sin(math.pi * tc / p.crouch_s)
        )
    # push-off: constant acceleration from rest to the take-off velocity
    tj = time[b_jump:b_flight] - time[b_jump]
    vx[b_jump:b_flight] = vx_to * tj / p.stance_s
    vz[b_jump:b_flight] = vz_to * tj / p.stance_s
    # ballistic flight
    tf = time[b_flight:b_land] - time[b_flight]
    vx[b_flight:b_land] = vx_to
    vz[b_flight:b_land] = vz_to - g * tf
    # landing: exponentially decaying oscillation
    tl = time[b_land:] - time[b_land]
    envelope = np.exp(-p.decay_per_s * tl)
    vx[b_land:] = vx_to * envelope * np.cos(p.omega_rad_s * tl)
    vz[b_land:] = -vz_to * envelope * np.cos(p.omega_rad_s * tl)
    pitch[b_land:] = p.pitch_amplitude_n_m_s * envelope * np.sin(p.omega_rad_s * tl)

    def integrate(v: np.ndarray, x0: float) -> np.ndarray:
        out = np.empty(n)
        out[0] = x0
        out[1:] = x0 + np.cumsum(0.5 * (v[1:] + v[:-1]) * dt)
        return out

    com_x = integrate(vx, 0.0)
    com_z = integrate(vz, p.standing_com_z_m)
    ax = np.gradient(vx, time)
    az = np.gradient(vz, time)
    in_flight = phase == "flight"
    contact = ~in_flight

    cols: dict[str, np.ndarray] = {
        "time_s": time,
        "phase": phase,
        "com_x_m": com_x,
        "com_y_m": np.zeros(n),
        "com_z_m": com_z,
        "com_vx_m_per_s": vx,
        "com_vy_m_per_s": np.zeros(n),
        "com_vz_m_per_s": vz,
        "hg_pitch_n_m_s": pitch,
        "hg_pitch_rate_n_m": np.gradient(pitch, time),
        "hg_roll_n_m_s": np.zeros(n),
        "hg_yaw_n_m_s": np.zeros(n),
        "qp_status": np.asarray(["ok"] * n, dtype=object),
        "fallback": np.zeros(n, dtype=bool),
    }
    ref_vx = vx.copy()
    ref_vz = vz.copy()
    plan_vx = vx_to if math.isnan(p.plan_takeoff_vx_m_per_s) else p.plan_takeoff_vx_m_per_s
    plan_vz = vz_to if math.isnan(p.plan_takeoff_vz_m_per_s) else p.plan_takeoff_vz_m_per_s
    ref_vx[b_jump:b_flight] = plan_vx * tj / p.stance_s
    ref_vz[b_jump:b_flight] = plan_vz * tj / p.stance_s
    ref_vx[b_land:] = 0.0
    ref_vz[b_land:] = 0.0
    cols["ref_com_vx_m_per_s"] = ref_vx
    cols["ref_com_vz_m_per_s"] = ref_vz
    cols["ref_com_x_m"] = integrate(ref_vx, 0.0)
    cols["ref_com_z_m"] = integrate(ref_vz, p.standing_com_z_m)

    # joints: constant |tau| and |qd|, the speed switching sign at joint_switch_hz
    sign = np.where(np.sin(2.0 * math.pi * p.joint_switch_hz * time + 0.5) >= 0.0, 1.0, -1.0)
    for scale in (p.leg_phase_scale, p.arm_phase_scale):
        if len(scale) != len(PHASES):
            raise ArmswingError(f"synthetic run: a phase scale needs {len(PHASES)} factors")
    leg_scale = np.repeat(np.asarray(p.leg_phase_scale, dtype=float), counts)
    arm_scale = np.repeat(np.asarray(p.arm_phase_scale, dtype=float), counts)
    for joint in (*p.leg_joints, *p.arm_joints):
        is_arm = joint in p.arm_joints
        speed = p.arm_speed_rad_s if is_arm else p.leg_speed_rad_s
        torque = (p.arm_torque_nm * arm_scale) if is_arm else (p.leg_torque_nm * leg_scale)
        qd = speed * sign
        cols[f"q_{joint}_rad"] = integrate(qd, 0.0)
        cols[f"qd_{joint}_rad_s"] = qd
        cols[f"tau_cmd_{joint}_nm"] = torque.copy()
        cols[f"tau_{joint}_nm"] = torque.copy()

    weight = p.mass_kg * g
    for foot, y in zip(FEET, (0.1, -0.1), strict=True):
        fz = np.where(contact, 0.5 * (weight + p.mass_kg * az), 0.0)
        fx = np.where(contact, 0.5 * p.mass_kg * ax, 0.0)
        foot_x = np.zeros(n)
        if n_stance:
            foot_x[b_jump:b_flight] = p.stance_slip_m * tj / p.stance_s
        foot_x[b_flight:b_land] = com_x[b_flight:b_land] - com_x[b_flight] + foot_x[b_flight - 1]
        foot_x[b_land:] = foot_x[b_land - 1] if b_land > 0 else 0.0
        foot_z = np.where(in_flight, com_z - com_z[b_flight - 1] if n_flight else 0.0, 0.0)
        cols[f"grf_{foot}_x_n"] = fx
        cols[f"grf_{foot}_y_n"] = np.zeros(n)
        cols[f"grf_{foot}_z_n"] = fz
        cols[f"foot_{foot}_x_m"] = foot_x
        cols[f"foot_{foot}_y_m"] = np.full(n, y)
        cols[f"foot_{foot}_z_m"] = foot_z
        cols[f"contact_{foot}"] = contact.copy()

    def switch(k: int, present: bool) -> float | None:
        return float(time[k]) if present and k < n else None

    metadata = {
        "armswing_version": __version__,
        "scenario": p.scenario,
        "config": {
            "synthetic": True,
            "scenario": p.scenario,
            "height_m": 0.15,
            "distance_m": 0.1,
        },
        "joint_names": [*p.leg_joints, *p.arm_joints],
        "arm_joints": list(p.arm_joints),
        "swing_joints": list(p.swing_joints),
        "robot": "synthetic",
        "mass_kg": p.mass_kg,
        "com_height_standing_m": p.standing_com_z_m,
        "plan": {
            "takeoff_vx_m_per_s": plan_vx,
            "takeoff_vz_m_per_s": plan_vz,
            "landing_duration_s": p.planned_landing_s,
        },
        "joint_limits_rad": {
            j: [-p.joint_limit_rad, p.joint_limit_rad] for j in (*p.leg_joints, *p.arm_joints)
        },
        "result": {
            "height_m": float(np.max(com_z) - p.standing_com_z_m),
            "distance_m": float(com_x[-1] - com_x[0]),
            "time_to_rest_s": None,
            "fell": False,
            "phase_switch_times_s": {
                "jumping": switch(b_jump, n_stance > 0),
                "flight": switch(b_flight, n_flight > 0),
                "landing": switch(b_land, n_landing > 0),
                "rest": None,
            },
        },
    }
    return Run(columns=cols, metadata=metadata)


def write_synthetic_run(run_dir: str | Path, jump: SyntheticJump | None = None) -> Run:
    """Make a synthetic run and write it as a run directory; returns the loaded-back run."""
    from armswing.experiment.run_log import load_run

    write_run(make_synthetic_run(jump), run_dir)
    return load_run(run_dir)


def paper_like_synthetic_jumps() -> dict[str, SyntheticJump]:
    """Synthetic AS and NAS jumps shaped like the paper's claims (AS: faster settling,
    less leg work, some arm work). They exercise the report; they are not results."""
    return {
        "AS": SyntheticJump(
            scenario="AS",
            takeoff_vx_m_per_s=0.32,
            flight_s=0.36,
            decay_per_s=3.0,
            pitch_amplitude_n_m_s=1.5,
            leg_torque_nm=18.0,
            arm_speed_rad_s=3.0,
        ),
        "NAS": SyntheticJump(
            scenario="NAS",
            takeoff_vx_m_per_s=0.28,
            flight_s=0.34,
            decay_per_s=1.4,
            pitch_amplitude_n_m_s=3.0,
            leg_torque_nm=24.0,
            arm_speed_rad_s=0.0,
        ),
    }
