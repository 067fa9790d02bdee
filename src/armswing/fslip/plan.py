"""The :class:`Plan`: the three phases of a jump on one time base, sampled at any time.

Time runs from the onset of actuation (t = 0, crouched rest) through take-off, touchdown
and the final rest. Positions are in the world frame (x forward, z up, ground at z = 0,
the initial stance foot at x = 0). Between the knots of a stance phase the plan is
interpolated as trapezoidal collocation implies: controls, accelerations and the leg
force linearly, and each state quadratically from the derivatives at the knots,
``s(t) = s_i + f_i tau + (f_{i+1} - f_i) tau^2 / (2 dT)`` (exact at the knots, continuous,
and its derivative is the linear interpolation of ``f``). The flight is closed-form
(:class:`~armswing.fslip.flight.FlightPhase`).

For the control loop, :meth:`StanceTrajectory.sample_at` samples a stance phase at one time
with Python floats on knot lists cached per phase (:class:`StancePoint`): the same
arithmetic, in the same order, as :meth:`StanceTrajectory.sample` (``np.interp`` and the
quadratic above), so the same bits, without the whole-array machinery. The cache is built
on first use: the knot arrays of a phase are not to be changed in place after it is sampled.

A plan saves to and loads from one deterministic JSON file (floats written with full
precision, keys sorted).
"""

from __future__ import annotations

import dataclasses
import json
from bisect import bisect_right
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from armswing.errors import ConfigError
from armswing.fslip.flight import FlightPhase
from armswing.fslip.params import FslipParams, LegSpeedLimits, PlannerSettings

PLAN_FORMAT = "armswing-fslip-plan/1"
PHASES = ("jumping", "flight", "landing")
# Quantities of a sample: name -> shape of one sample (() scalar, (2,) an (x, z) vector).
SAMPLE_FIELDS: dict[str, tuple[int, ...]] = {
    "com_position_in_world_m": (2,),
    "com_velocity_in_world_m_s": (2,),
    "com_acceleration_in_world_m_s2": (2,),
    "leg_length_m": (),
    "leg_angle_rad": (),
    "flywheel_angle_rad": (),
    "flywheel_rate_rad_s": (),
    "flywheel_torque_nm": (),
    "leg_force_n": (),
    "rest_length_m": (),
    "foot_position_in_world_m": (2,),
}


def _quadratic(
    t: np.ndarray, knots_s: np.ndarray, value: np.ndarray, rate: np.ndarray
) -> np.ndarray:
    """Trapezoidal-collocation interpolation of a state with knot values and knot rates."""
    i = np.clip(np.searchsorted(knots_s, t, side="right") - 1, 0, len(knots_s) - 2)
    h = knots_s[i + 1] - knots_s[i]
    s = t - knots_s[i]
    if value.ndim == 2:
        s = s[:, None]
        h = h[:, None]
    return value[i] + rate[i] * s + (rate[i + 1] - rate[i]) * s * s / (2.0 * h)


def _linear(t: np.ndarray, knots_s: np.ndarray, value: np.ndarray) -> np.ndarray:
    if value.ndim == 2:
        return np.stack([np.interp(t, knots_s, value[:, j]) for j in range(value.shape[1])], -1)
    return np.interp(t, knots_s, value)


def _quadratic_at(
    t: float, i: int, knots_s: list[float], value: list[float], rate: list[float]
) -> float:
    """:func:`_quadratic` at one time ``t`` in interval ``i`` (the same operations in order)."""
    h = knots_s[i + 1] - knots_s[i]
    s = t - knots_s[i]
    return value[i] + rate[i] * s + (rate[i + 1] - rate[i]) * s * s / (2.0 * h)


def _interp_at(t: float, j: int, knots_s: list[float], value: list[float]) -> float:
    """``np.interp(t, knots_s, value)`` for one ``t`` within the knots, ``j`` its knot
    interval (``bisect_right(knots_s, t) - 1``): numpy's own steps (``compiled_base.c``)."""
    if t != t:
        return t
    if j == len(knots_s) - 1 or knots_s[j] == t:
        return value[j]
    slope = (value[j + 1] - value[j]) / (knots_s[j + 1] - knots_s[j])
    out = slope * (t - knots_s[j]) + value[j]
    if out != out:
        out = slope * (t - knots_s[j + 1]) + value[j + 1]
        if out != out and value[j] == value[j + 1]:
            out = value[j]
    return out


class _StanceKnots:
    """A stance phase's knot arrays as Python float lists, for :meth:`StanceTrajectory.sample_at`."""

    __slots__ = (
        "com_ax",
        "com_az",
        "com_vx",
        "com_vz",
        "com_x",
        "com_z",
        "cop_x",
        "cop_z",
        "end_s",
        "flywheel_acceleration",
        "flywheel_angle",
        "flywheel_rate",
        "flywheel_torque",
        "last_interval",
        "leg_force",
        "rest_length",
        "start_s",
        "time_s",
    )

    def __init__(self, stance: StanceTrajectory) -> None:
        self.time_s: list[float] = stance.time_s.tolist()
        self.start_s = self.time_s[0]
        self.end_s = self.time_s[-1]
        self.last_interval = len(self.time_s) - 2
        self.com_x, self.com_z = stance.com_position_in_world_m.T.tolist()
        self.com_vx, self.com_vz = stance.com_velocity_in_world_m_s.T.tolist()
        self.com_ax, self.com_az = stance.com_acceleration_in_world_m_s2.T.tolist()
        self.flywheel_angle: list[float] = stance.flywheel_angle_rad.tolist()
        self.flywheel_rate: list[float] = stance.flywheel_rate_rad_s.tolist()
        # As in StanceTrajectory.sample: the knot rates of thetad, tau / I, elementwise.
        self.flywheel_acceleration: list[float] = (
            stance.flywheel_torque_nm / stance.flywheel_inertia_kg_m2
        ).tolist()
        self.flywheel_torque: list[float] = stance.flywheel_torque_nm.tolist()
        self.leg_force: list[float] = stance.leg_force_n.tolist()
        self.rest_length: list[float] = stance.rest_length_m.tolist()
        self.cop_x, self.cop_z = stance.cop_in_world_m.T.tolist()


# The (x, z) fields of a sample -> the StancePoint attributes of their components.
_POINT_XZ = {
    "com_position_in_world_m": ("com_x_m", "com_z_m"),
    "com_velocity_in_world_m_s": ("com_vx_m_s", "com_vz_m_s"),
    "com_acceleration_in_world_m_s2": ("com_ax_m_s2", "com_az_m_s2"),
    "foot_position_in_world_m": ("foot_x_m", "foot_z_m"),
}


class StancePoint(Mapping[str, np.ndarray]):
    """A stance phase at one time (:meth:`StanceTrajectory.sample_at`), as Python floats.

    The CoM and flywheel quantities are computed on sampling; the foot, leg and leg force
    when asked for. As a mapping it reads like :meth:`StanceTrajectory.sample` at one time:
    ``point[name]`` is that sample's array of shape ``(1, *SAMPLE_FIELDS[name])``, equal bit
    for bit.
    """

    __slots__ = (
        "_j",
        "_knots",
        "com_ax_m_s2",
        "com_az_m_s2",
        "com_vx_m_s",
        "com_vz_m_s",
        "com_x_m",
        "com_z_m",
        "flywheel_angle_rad",
        "flywheel_rate_rad_s",
        "flywheel_torque_nm",
        "t_s",
    )

    def __init__(self, knots: _StanceKnots, t_s: float) -> None:
        t = min(max(t_s, knots.start_s), knots.end_s)  # np.clip, NaN kept
        ts = knots.time_s
        j = bisect_right(ts, t) - 1
        i = min(max(j, 0), knots.last_interval)
        self.t_s = t
        self._knots = knots
        self._j = j
        self.com_x_m = _quadratic_at(t, i, ts, knots.com_x, knots.com_vx)
        self.com_z_m = _quadratic_at(t, i, ts, knots.com_z, knots.com_vz)
        self.com_vx_m_s = _quadratic_at(t, i, ts, knots.com_vx, knots.com_ax)
        self.com_vz_m_s = _quadratic_at(t, i, ts, knots.com_vz, knots.com_az)
        self.com_ax_m_s2 = _interp_at(t, j, ts, knots.com_ax)
        self.com_az_m_s2 = _interp_at(t, j, ts, knots.com_az)
        self.flywheel_angle_rad = _quadratic_at(t, i, ts, knots.flywheel_angle, knots.flywheel_rate)
        self.flywheel_rate_rad_s = _quadratic_at(
            t, i, ts, knots.flywheel_rate, knots.flywheel_acceleration
        )
        self.flywheel_torque_nm = _interp_at(t, j, ts, knots.flywheel_torque)

    # ------------------------------------------------- quantities computed when asked for
    @property
    def foot_x_m(self) -> float:
        return _interp_at(self.t_s, self._j, self._knots.time_s, self._knots.cop_x)

    @property
    def foot_z_m(self) -> float:
        return _interp_at(self.t_s, self._j, self._knots.time_s, self._knots.cop_z)

    @property
    def leg_length_m(self) -> float:
        return float(np.hypot(self.com_x_m - self.foot_x_m, self.com_z_m - self.foot_z_m))

    @property
    def leg_angle_rad(self) -> float:
        return float(np.arctan2(self.com_x_m - self.foot_x_m, self.com_z_m - self.foot_z_m))

    @property
    def leg_force_n(self) -> float:
        return _interp_at(self.t_s, self._j, self._knots.time_s, self._knots.leg_force)

    @property
    def rest_length_m(self) -> float:
        return _interp_at(self.t_s, self._j, self._knots.time_s, self._knots.rest_length)

    # ------------------------------------------------- the mapping of StanceTrajectory.sample
    def __getitem__(self, name: str) -> np.ndarray:
        xz = _POINT_XZ.get(name)
        if xz is not None:
            return np.array([[getattr(self, xz[0]), getattr(self, xz[1])]])
        if name in SAMPLE_FIELDS:
            return np.array([getattr(self, name)])
        raise KeyError(name)

    def __iter__(self) -> Iterator[str]:
        return iter(SAMPLE_FIELDS)

    def __len__(self) -> int:
        return len(SAMPLE_FIELDS)

    def __repr__(self) -> str:
        return f"StancePoint(t_s={self.t_s!r})"


@dataclass(frozen=True)
class StanceTrajectory:
    """One stance phase at its knots (world frame).

    Attributes:
        phase: "jumping" or "landing".
        time_s: Knot times (N,).
        com_position_in_world_m, com_velocity_in_world_m_s, com_acceleration_in_world_m_s2:
            (N, 2) CoM (x, z) and its derivatives.
        flywheel_angle_rad, flywheel_rate_rad_s, flywheel_torque_nm: (N,) theta, thetad, tau.
        rest_length_m: (N,) leg rest length r0 (the control of eq. 4).
        leg_force_n: (N,) leg force Fs, eq. (4).
        cop_in_world_m: (N, 2) the F-SLIP foot: the centre of pressure, within the soles.
        feet_midpoint_in_world_m: (2,) midpoint of the two soles (the stance feet).
        flywheel_inertia_kg_m2: I, to turn tau into thetadd (eq. 3).
    """

    phase: str
    time_s: np.ndarray
    com_position_in_world_m: np.ndarray
    com_velocity_in_world_m_s: np.ndarray
    com_acceleration_in_world_m_s2: np.ndarray
    flywheel_angle_rad: np.ndarray
    flywheel_rate_rad_s: np.ndarray
    flywheel_torque_nm: np.ndarray
    rest_length_m: np.ndarray
    leg_force_n: np.ndarray
    cop_in_world_m: np.ndarray
    feet_midpoint_in_world_m: np.ndarray
    flywheel_inertia_kg_m2: float

    ARRAYS = (
        "time_s",
        "com_position_in_world_m",
        "com_velocity_in_world_m_s",
        "com_acceleration_in_world_m_s2",
        "flywheel_angle_rad",
        "flywheel_rate_rad_s",
        "flywheel_torque_nm",
        "rest_length_m",
        "leg_force_n",
        "cop_in_world_m",
        "feet_midpoint_in_world_m",
    )

    @property
    def start_s(self) -> float:
        return float(self.time_s[0])

    @property
    def end_s(self) -> float:
        return float(self.time_s[-1])

    @cached_property
    def _knots(self) -> _StanceKnots:
        return _StanceKnots(self)

    def __getstate__(self) -> dict[str, Any]:
        # The sampling cache is derived from the fields: rebuilt where used, never pickled.
        state = dict(self.__dict__)
        state.pop("_knots", None)
        return state

    def leg_at_knots(self) -> tuple[np.ndarray, np.ndarray]:
        """Leg length [m] and angle beta [rad] at the knots."""
        rel = self.com_position_in_world_m - self.cop_in_world_m
        return np.hypot(rel[:, 0], rel[:, 1]), np.arctan2(rel[:, 0], rel[:, 1])

    def sample(self, t_s: np.ndarray) -> dict[str, np.ndarray]:
        t = np.clip(np.asarray(t_s, dtype=float), self.start_s, self.end_s)
        ts = self.time_s
        pos = _quadratic(t, ts, self.com_position_in_world_m, self.com_velocity_in_world_m_s)
        vel = _quadratic(t, ts, self.com_velocity_in_world_m_s, self.com_acceleration_in_world_m_s2)
        thd_rate = self.flywheel_torque_nm / self.flywheel_inertia_kg_m2
        foot = _linear(t, ts, self.cop_in_world_m)
        rel = pos - foot
        return {
            "com_position_in_world_m": pos,
            "com_velocity_in_world_m_s": vel,
            "com_acceleration_in_world_m_s2": _linear(t, ts, self.com_acceleration_in_world_m_s2),
            "leg_length_m": np.hypot(rel[:, 0], rel[:, 1]),
            "leg_angle_rad": np.arctan2(rel[:, 0], rel[:, 1]),
            "flywheel_angle_rad": _quadratic(
                t, ts, self.flywheel_angle_rad, self.flywheel_rate_rad_s
            ),
            "flywheel_rate_rad_s": _quadratic(t, ts, self.flywheel_rate_rad_s, thd_rate),
            "flywheel_torque_nm": _linear(t, ts, self.flywheel_torque_nm),
            "leg_force_n": _linear(t, ts, self.leg_force_n),
            "rest_length_m": _linear(t, ts, self.rest_length_m),
            "foot_position_in_world_m": foot,
        }

    def sample_at(self, t_s: float) -> StancePoint:
        """The phase at one time ``t_s`` (clipped to its span): :meth:`sample` at one time,
        the same values bit for bit, for a fraction of its cost (the control tick's path)."""
        return StancePoint(self._knots, float(t_s))

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            name: np.asarray(getattr(self, name)).tolist() for name in self.ARRAYS
        }
        out["phase"] = self.phase
        out["flywheel_inertia_kg_m2"] = self.flywheel_inertia_kg_m2
        return out

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> StanceTrajectory:
        arrays = {name: np.asarray(data[name], dtype=float) for name in cls.ARRAYS}
        return cls(
            phase=str(data["phase"]),
            flywheel_inertia_kg_m2=float(data["flywheel_inertia_kg_m2"]),
            **arrays,
        )


@dataclass(frozen=True)
class PlanSample:
    """The plan at one time (world frame; see :data:`SAMPLE_FIELDS` for the quantities)."""

    t_s: float
    phase: str
    com_position_in_world_m: np.ndarray
    com_velocity_in_world_m_s: np.ndarray
    com_acceleration_in_world_m_s2: np.ndarray
    leg_length_m: float
    leg_angle_rad: float
    flywheel_angle_rad: float
    flywheel_rate_rad_s: float
    flywheel_torque_nm: float
    leg_force_n: float
    rest_length_m: float
    foot_position_in_world_m: np.ndarray


@dataclass(frozen=True)
class Plan:
    """A planned jump: jumping, flight and landing phases on one time base.

    Attributes:
        height_m, distance_m: The target: CoM apex above its standing height, and CoM
            horizontal travel from the initial rest to the final rest.
        arm_swing: True for AS (flywheel torque free within its bounds), False for NAS.
        jumping, landing: The stance phases at their knots.
        flight: The flight phase (closed form).
        params, settings: What the plan was made with.
        cost_jumping, cost_landing: Eq. (11) of each stance phase.
        solver: Solver statistics per phase (status, iterations, wall time).
        warm_start: Raw solver vectors per phase (``w``, ``lam_x``, ``lam_g``) for replanning.
    """

    height_m: float
    distance_m: float
    arm_swing: bool
    jumping: StanceTrajectory
    flight: FlightPhase
    landing: StanceTrajectory
    params: FslipParams
    settings: PlannerSettings
    cost_jumping: float
    cost_landing: float
    solver: dict[str, Any] = field(default_factory=dict)
    warm_start: dict[str, dict[str, np.ndarray]] = field(default_factory=dict, repr=False)

    # ------------------------------------------------------------------ times
    @property
    def cost(self) -> float:
        """Total cost: eq. (11) of the jumping phase plus the same of the landing phase."""
        return self.cost_jumping + self.cost_landing

    @property
    def takeoff_s(self) -> float:
        return self.jumping.end_s

    @property
    def touchdown_s(self) -> float:
        return self.landing.start_s

    @property
    def duration_s(self) -> float:
        return self.landing.end_s

    @property
    def phase_start_s(self) -> dict[str, float]:
        return {"jumping": 0.0, "flight": self.takeoff_s, "landing": self.touchdown_s}

    @property
    def phase_end_s(self) -> dict[str, float]:
        return {"jumping": self.takeoff_s, "flight": self.touchdown_s, "landing": self.duration_s}

    @property
    def takeoff_velocity_in_world_m_s(self) -> np.ndarray:
        """Planned take-off CoM velocity (xd^tf, zd^tf) of eqs. (6)-(7)."""
        return self.jumping.com_velocity_in_world_m_s[-1].copy()

    @property
    def stance_foot_in_world_m(self) -> np.ndarray:
        """Midpoint of the soles during the jumping phase (x, z) [m]."""
        return self.jumping.feet_midpoint_in_world_m.copy()

    @property
    def landing_foot_in_world_m(self) -> np.ndarray:
        """Midpoint of the soles after touchdown (x, z) [m]: the capture point, eqs. (12)-(13)."""
        return self.landing.feet_midpoint_in_world_m.copy()

    def phase_at(self, t_s: float) -> str:
        """Phase label at time t: phases are [start, end), the last one closed."""
        if t_s < self.takeoff_s:
            return "jumping"
        if t_s < self.touchdown_s:
            return "flight"
        return "landing"

    # ---------------------------------------------------------------- sampling
    def sample_many(self, t_s: np.ndarray) -> dict[str, np.ndarray]:
        """All quantities at times ``t_s`` (n,), plus ``"phase"`` (n,) labels; clipped to the plan."""
        t = np.clip(np.atleast_1d(np.asarray(t_s, dtype=float)), 0.0, self.duration_s)
        n = len(t)
        out = {name: np.zeros((n, *shape)) for name, shape in SAMPLE_FIELDS.items()}
        labels = np.array([self.phase_at(float(ti)) for ti in t])
        for phase, part in (
            ("jumping", self.jumping),
            ("flight", self.flight),
            ("landing", self.landing),
        ):
            sel = labels == phase
            if sel.any():
                values = part.sample(t[sel])
                for name in SAMPLE_FIELDS:
                    out[name][sel] = values[name]
        out["t_s"] = t
        out["phase"] = labels
        return out

    def sample(self, t_s: float) -> PlanSample:
        """The plan at one time ``t_s`` [s] (clipped to ``[0, duration_s]``)."""
        values = self.sample_many(np.array([t_s]))
        kwargs: dict[str, Any] = {}
        for name, shape in SAMPLE_FIELDS.items():
            kwargs[name] = values[name][0].copy() if shape else float(values[name][0])
        return PlanSample(t_s=float(values["t_s"][0]), phase=str(values["phase"][0]), **kwargs)

    def knots(self) -> dict[str, np.ndarray]:
        """The plan at the stance knots and at ``settings.flight_knots`` flight samples."""
        t_flight = np.linspace(self.takeoff_s, self.touchdown_s, self.settings.flight_knots)[1:-1]
        t = np.concatenate([self.jumping.time_s, t_flight, self.landing.time_s])
        parts = [
            self.jumping.sample(self.jumping.time_s),
            self.flight.sample(t_flight),
            self.landing.sample(self.landing.time_s),
        ]
        out = {name: np.concatenate([p[name] for p in parts]) for name in SAMPLE_FIELDS}
        out["t_s"] = t
        out["phase"] = np.array(
            ["jumping"] * len(self.jumping.time_s)
            + ["flight"] * len(t_flight)
            + ["landing"] * len(self.landing.time_s)
        )
        return out

    # ---------------------------------------------------------------- files
    def to_json(self) -> dict[str, Any]:
        return {
            "format": PLAN_FORMAT,
            "height_m": self.height_m,
            "distance_m": self.distance_m,
            "arm_swing": self.arm_swing,
            "jumping": self.jumping.to_json(),
            "flight": dataclasses.asdict(self.flight),
            "landing": self.landing.to_json(),
            "params": dataclasses.asdict(self.params),
            "settings": dataclasses.asdict(self.settings),
            "cost_jumping": self.cost_jumping,
            "cost_landing": self.cost_landing,
            "solver": self.solver,
            "warm_start": {
                phase: {k: np.asarray(v).tolist() for k, v in vecs.items()}
                for phase, vecs in self.warm_start.items()
            },
        }

    def save(self, path: str | Path) -> Path:
        """Write the plan as JSON (deterministic: sorted keys, full-precision floats)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_json(), sort_keys=True, indent=1) + "\n")
        return path

    @classmethod
    def load(cls, path: str | Path) -> Plan:
        """Read a plan written by :meth:`save`.

        Raises:
            ConfigError: the file is missing, not JSON, or not a plan of this format.
        """
        path = Path(path)
        if not path.is_file():
            raise ConfigError(
                f"plan file '{path}' does not exist: expected a JSON file from "
                "Plan.save or 'armswing plan'"
            )
        try:
            data = json.loads(path.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as e:
            raise ConfigError(f"plan file '{path}' is not valid JSON: {e}") from None
        if not isinstance(data, dict) or data.get("format") != PLAN_FORMAT:
            found = data.get("format") if isinstance(data, dict) else type(data).__name__
            raise ConfigError(f"plan file '{path}' has format {found!r}; expected {PLAN_FORMAT!r}")
        try:
            flight = dict(data["flight"])
            for key in ("takeoff_com_in_world_m", "takeoff_com_velocity_in_world_m_s"):
                flight[key] = tuple(float(v) for v in flight[key])
            return cls(
                height_m=float(data["height_m"]),
                distance_m=float(data["distance_m"]),
                arm_swing=bool(data["arm_swing"]),
                jumping=StanceTrajectory.from_json(data["jumping"]),
                flight=FlightPhase(**flight),
                landing=StanceTrajectory.from_json(data["landing"]),
                params=_params_from_json(data["params"]),
                settings=PlannerSettings(**data["settings"]),
                cost_jumping=float(data["cost_jumping"]),
                cost_landing=float(data["cost_landing"]),
                solver=dict(data["solver"]),
                warm_start={
                    phase: {k: np.asarray(v, dtype=float) for k, v in vecs.items()}
                    for phase, vecs in data["warm_start"].items()
                },
            )
        except (KeyError, TypeError, ValueError) as e:
            raise ConfigError(f"plan file '{path}' is incomplete or malformed: {e!r}") from None


def _params_from_json(data: dict[str, Any]) -> FslipParams:
    """:class:`FslipParams` from its ``dataclasses.asdict`` form (the leg speed limits nested)."""
    fields = dict(data)
    if fields.get("leg_speed") is not None:
        fields["leg_speed"] = LegSpeedLimits.from_json(fields["leg_speed"])
    return FslipParams(**fields)
