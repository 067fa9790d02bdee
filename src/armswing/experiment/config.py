"""Configuration of one jump run (paper sec. V), as a frozen dataclass read from TOML.

A run is described completely by a :class:`JumpConfig`; its ``to_dict()`` goes into
``run.json`` so that any run can be repeated and any log re-analysed.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from armswing.errors import ConfigError
from armswing.experiment.perturbations import Perturbations
from armswing.fslip.params import PlannerSettings
from armswing.planning.registry import DEFAULT_PLANNER, PLANNERS, check_planner_name
from armswing.wbc.config import WbcConfig
from armswing.wbc.overrides import base_config, phase_with_overrides
from armswing.wbc.profiles import (
    CONTROLLER_PHASES,
    EXTRA_TASKS,
    PROFILES,
    ControllerProfile,
    PhaseWbc,
)

SCENARIOS = ("AS", "NAS")


@dataclass(frozen=True)
class JumpConfig:
    """One simulated jump.

    Attributes:
        scenario: "AS" (arm swing: flywheel free in the plan, arms moved by the WBC) or
            "NAS" (no arm swing: flywheel locked, arms held at their nominal posture).
        height_m: Motion height h: CoM apex above its standing height (docs/paper-notes.md).
        distance_m: Motion distance d: CoM displacement from the initial to the final rest
            (negative: a backward jump).
        robot: Robot config TOML; None for Purple.
        control_rate_hz: Whole-body controller rate.
        sim_timestep_s: MuJoCo time step (the control period is a whole number of steps).
        stand_s: Standing still before anything moves.
        crouch_s: Moving from standing to the plan's crouch (smooth CoM trajectory).
        settle_s: Holding the crouch before the push-off.
        takeoff_guard_s: Still in contact this long after the planned take-off: the jump is
            reported as failed to take off and the landing controller takes over.
        takeoff_debounce_s: Both feet must be off the ground this long for a take-off
            (the take-off time is the first airborne tick).
        touchdown_min_flight_s: No touch-down is accepted this soon after take-off.
        timeout_after_touchdown_s: The run ends this long after touch-down if not at rest.
        rest_speed_m_per_s: Each of |vx|, |vy| and |vz| of the CoM below this counts as
            rest (every axis: a sideways motion is not rest).
        rest_momentum_n_m_s: Each component (roll, pitch, yaw) of the centroidal angular
            momentum below this, in absolute value, counts as rest.
        rest_dwell_s: Rest must hold this long to count (the rest time is its start).
        record_after_rest_s: The run goes on this long after rest is confirmed, so that the
            log shows the robot staying at rest.
        landing_tolerance_m: A run at rest whose CoM is farther than this from its target
            (horizontally: ``|(dx - d, dy)|``, :mod:`armswing.experiment.status`) ends
            ``off_target``; > 0.
        ground_height_m: Height of the floor.
        landing_step_m: The floor rises by this much at take-off (negative: it drops), so the
            robot lands on a step: a touch-down earlier or later than planned.
        controller: The controller profile, ``"paper"`` (the paper's tasks per phase, as
            written) or ``"armswing"`` (with this project's extra tasks); see
            :mod:`armswing.wbc.profiles`.
        controller_switches: Extra-task switches changed from the profile's
            (``{"flight_torso_level": False, ...}``, names of
            :data:`~armswing.wbc.profiles.EXTRA_TASKS`).
        wbc: WBC gains, weights and constraint settings overriding the defaults, as a
            table mirroring :class:`~armswing.wbc.config.WbcConfig`
            (``{"com": {"kp": 200.0}, "landing": {"torso_level": {"weight": 50.0}}}``;
            :mod:`armswing.wbc.overrides`).
        planner: The jump planner, by name (:data:`armswing.planning.PLANNERS`: ``"fslip"``,
            the F-SLIP model of sec. III); TOML ``jump.planner``, ``--planner``.
        planner_overrides: Jump planner settings overriding the defaults, as a table of
            :class:`~armswing.fslip.params.PlannerSettings` fields (``{"jump_duration_s":
            0.3, "joint_speed_fraction": 0.6}``; TOML ``[planner]``).
        arm_mass_scale: The arms this many times heavier, the mass taken from the torso
            (total mass unchanged) and the arm joints' torque limits scaled alike; a change
            of the robot, for the planner, the controller and the simulator
            (:func:`armswing.robot.robot.arm_mass_redistribution`).
        perturbation: What the simulated world does that the controller does not model
            (model mismatch, delay, noise, a push; :mod:`armswing.experiment.perturbations`);
            all off by default.
        jump_count: Jumps in a series (1: one jump from rest to rest); each jump after the
            first starts from the previous one's touch-down, replanned from the measured
            state (:mod:`armswing.experiment.series`).
        series_targets: Per-jump ``(height_m, distance_m)`` of a series (TOML
            ``[[series.jump]]``); empty: every jump at ``height_m`` and ``distance_m``.
        replan_mode: ``"deterministic"`` (a replan's wall time is logged against its budget
            but does not change the run, so runs are bit-identical) or ``"realtime"`` (a
            replan over its budget is not used: the robot lands on the current plan).
        highest_jump: Plan the highest jump the planner finds at ``distance_m`` (the
            F-SLIP planner's bisection, the whole-body optimiser's highest apex under the
            program the controller tracks) instead of a jump to ``height_m``, which is
            then not used; TOML ``jump.highest_jump``, ``--height highest``. Single jumps
            only.
    """

    scenario: str = "AS"
    height_m: float = 0.15
    distance_m: float = 0.10
    robot: str | None = None
    control_rate_hz: float = 1000.0
    sim_timestep_s: float = 0.0005
    stand_s: float = 0.3
    crouch_s: float = 0.8
    settle_s: float = 0.3
    takeoff_guard_s: float = 0.15
    takeoff_debounce_s: float = 0.005
    touchdown_min_flight_s: float = 0.05
    timeout_after_touchdown_s: float = 4.0
    rest_speed_m_per_s: float = 0.01
    rest_momentum_n_m_s: float = 0.05
    rest_dwell_s: float = 0.3
    record_after_rest_s: float = 0.5
    landing_tolerance_m: float = 0.02
    ground_height_m: float = 0.0
    landing_step_m: float = 0.0
    controller: str = "armswing"
    controller_switches: dict[str, bool] = field(default_factory=dict)
    wbc: dict[str, Any] = field(default_factory=dict)
    planner: str = DEFAULT_PLANNER
    planner_overrides: dict[str, Any] = field(default_factory=dict)
    arm_mass_scale: float = 1.0
    perturbation: Perturbations = field(default_factory=Perturbations)
    jump_count: int = 1
    series_targets: tuple[tuple[float, float], ...] = ()
    replan_mode: str = "deterministic"
    highest_jump: bool = False

    def __post_init__(self) -> None:
        self._check_series()
        if not isinstance(self.perturbation, Perturbations):
            object.__setattr__(self, "perturbation", Perturbations.from_table(self.perturbation))
        if self.scenario not in SCENARIOS:
            raise ConfigError(f"scenario must be one of {SCENARIOS}, got {self.scenario!r}")
        if self.controller not in PROFILES:
            raise ConfigError(f"controller must be one of {PROFILES}, got {self.controller!r}")
        for name, value in self.controller_switches.items():
            if name not in EXTRA_TASKS:
                raise ConfigError(
                    f"unknown controller switch {name!r}; known switches are {sorted(EXTRA_TASKS)}"
                )
            if not isinstance(value, bool):
                raise ConfigError(
                    f"controller switch {name!r} must be true or false, got {value!r}"
                )
        if not isinstance(self.wbc, dict):
            raise ConfigError(f"jump config field 'wbc' must be a table, got {self.wbc!r}")
        for phase in CONTROLLER_PHASES:  # every WBC override checked now, by name
            self.phase_wbc(phase)
        check_planner_name(self.planner, "jump config field 'planner'")
        _ = self.planner_settings  # every planner setting checked now, by name
        for f in fields(self):
            value = getattr(self, f.name)
            if f.type == "float" and not (isinstance(value, int | float) and math.isfinite(value)):
                raise ConfigError(
                    f"jump config field '{f.name}' must be a finite number, got {value!r}"
                )
        positive = (
            "control_rate_hz",
            "sim_timestep_s",
            "rest_dwell_s",
            "rest_speed_m_per_s",
            "rest_momentum_n_m_s",
            "timeout_after_touchdown_s",
            "landing_tolerance_m",
            "arm_mass_scale",
        )
        for name in positive:
            if getattr(self, name) <= 0.0:
                raise ConfigError(
                    f"jump config field '{name}' must be > 0, got {getattr(self, name)}"
                )
        for name in (
            "stand_s",
            "crouch_s",
            "settle_s",
            "takeoff_guard_s",
            "takeoff_debounce_s",
            "touchdown_min_flight_s",
            "record_after_rest_s",
        ):
            if getattr(self, name) < 0.0:
                raise ConfigError(
                    f"jump config field '{name}' must be >= 0, got {getattr(self, name)}"
                )
        if self.height_m <= 0.0:
            raise ConfigError(f"jump height must be > 0 m, got {self.height_m}")
        steps = 1.0 / (self.control_rate_hz * self.sim_timestep_s)
        if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
            raise ConfigError(
                f"the control period 1/{self.control_rate_hz} s must be a whole number of "
                f"simulation steps of {self.sim_timestep_s} s"
            )
        self.perturbation.delay_in_ticks(self.control_dt_s)
        self._check_series_planner()

    def _check_series(self) -> None:
        count = self.jump_count
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise ConfigError(
                f"jump config field 'jump_count' must be an integer >= 1, got {count!r}"
            )
        if self.replan_mode not in REPLAN_MODES:
            raise ConfigError(
                f"jump config field 'replan_mode' must be one of {list(REPLAN_MODES)}, got "
                f"{self.replan_mode!r}"
            )
        targets = []
        for k, target in enumerate(self.series_targets):
            if isinstance(target, dict):
                unknown = sorted(set(target) - {"height_m", "distance_m"})
                if unknown or "height_m" not in target:
                    raise ConfigError(
                        f"series jump {k + 1} must have height_m (and distance_m), got {target!r}"
                    )
                target = (target["height_m"], target.get("distance_m", self.distance_m))
            if not (isinstance(target, tuple | list) and len(target) == 2):
                raise ConfigError(
                    f"series jump {k + 1} must be (height_m, distance_m), got {target!r}"
                )
            h, d = target
            for name, value in (("height_m", h), ("distance_m", d)):
                if (
                    isinstance(value, bool)
                    or not isinstance(value, int | float)
                    or not math.isfinite(value)
                ):
                    raise ConfigError(
                        f"series jump {k + 1}: {name} must be a finite number, got {value!r}"
                    )
            if h <= 0.0:
                raise ConfigError(f"series jump {k + 1}: height_m must be > 0, got {h}")
            targets.append((float(h), float(d)))
        object.__setattr__(self, "series_targets", tuple(targets))
        if targets and count not in (1, len(targets)):
            raise ConfigError(
                f"jump_count = {count} but {len(targets)} series targets are given; give one "
                "or the other"
            )

    def targets(self) -> tuple[tuple[float, float], ...]:
        """Each jump's (height_m, distance_m): the series targets, or the single target
        ``jump_count`` times."""
        if self.series_targets:
            return self.series_targets
        return ((self.height_m, self.distance_m),) * self.jump_count

    def _check_series_planner(self) -> None:
        if not isinstance(self.highest_jump, bool):
            raise ConfigError(
                f"jump config field 'highest_jump' must be true or false, got {self.highest_jump!r}"
            )
        if self.highest_jump and self.is_series:
            raise ConfigError(
                "a jump series plans each jump to its own target; highest_jump (--height "
                f"highest) is for a single jump, got jump_count = {len(self.targets())}"
            )
        if self.is_series and not PLANNERS[self.planner].plans_series:
            series = [name for name, p in PLANNERS.items() if p.plans_series]
            raise ConfigError(
                f"the planner {self.planner!r} plans no jump series; a series "
                f"(jump_count = {len(self.targets())}) needs one of {series}"
            )

    @property
    def is_series(self) -> bool:
        return len(self.targets()) > 1

    @property
    def arm_swing(self) -> bool:
        return self.scenario == "AS"

    @property
    def controller_profile(self) -> ControllerProfile:
        """The named profile with this config's switches applied."""
        return ControllerProfile.named(self.controller).with_switches(**self.controller_switches)

    def phase_wbc(self, phase: str) -> PhaseWbc:
        """The controller of ``phase``: the profile's tasks, with this config's WBC settings."""
        phase_wbc = self.controller_profile.phase(phase, base_config(self.wbc))
        return phase_with_overrides(phase_wbc, self.wbc)

    def resolved_wbc(self) -> dict[str, Any]:
        """Every phase's task list and full WBC settings, as recorded in run.json."""
        out = {}
        for phase in CONTROLLER_PHASES:
            p = self.phase_wbc(phase)
            out[phase] = {
                "tasks": list(p.tasks),
                "track_planned_flywheel": p.track_planned_flywheel,
                "config": asdict(p.config),
            }
        return out

    @property
    def control_dt_s(self) -> float:
        return 1.0 / self.control_rate_hz

    @property
    def substeps(self) -> int:
        return round(1.0 / (self.control_rate_hz * self.sim_timestep_s))

    @property
    def planner_settings(self) -> PlannerSettings:
        """The planner's settings: the defaults with :attr:`planner_overrides`' values."""
        overrides = self.planner_overrides
        if not isinstance(overrides, dict):
            raise ConfigError(
                f"jump config field 'planner_overrides' (the [planner] table) must be a table, "
                f"got {overrides!r}"
            )
        known = [f.name for f in fields(PlannerSettings)]
        unknown = sorted(set(overrides) - set(known))
        if unknown:
            raise ConfigError(
                f"unknown planner setting(s) {['planner.' + k for k in unknown]}; known "
                f"settings are {known}"
            )
        return PlannerSettings(**overrides)

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out["controller_switches"] = dict(sorted(self.controller_switches.items()))
        out["perturbation"] = self.perturbation.to_dict()
        out["series_targets"] = [list(t) for t in self.series_targets]
        out["wbc_resolved"] = self.resolved_wbc()
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> JumpConfig:
        """The config recorded in a run.json (its ``wbc_resolved`` is derived, not read)."""
        kwargs = {k: v for k, v in data.items() if k != "wbc_resolved"}
        if isinstance(kwargs.get("planner"), dict):  # a run.json from before the planners
            kwargs["planner_overrides"] = kwargs.pop("planner")
        if "series_targets" in kwargs:
            kwargs["series_targets"] = tuple(tuple(t) for t in kwargs["series_targets"])
        if "perturbation" in kwargs:
            kwargs["perturbation"] = Perturbations.from_table(kwargs["perturbation"], "run.json")
        return cls(**kwargs)

    def with_overrides(self, **overrides: Any) -> JumpConfig:
        return replace(self, **{k: v for k, v in overrides.items() if v is not None})


def jump_config_from_table(table: dict[str, Any], source: str = "<config>") -> JumpConfig:
    """A :class:`JumpConfig` from a TOML ``[jump]`` table, refusing unknown or mistyped keys."""
    known = {f.name: f for f in fields(JumpConfig)}
    kwargs: dict[str, Any] = {}
    for key, value in table.items():
        if key not in known:
            raise ConfigError(
                f"{source}: unknown field 'jump.{key}'; known fields are {sorted(known)}"
            )
        kind = known[key].type
        if kind == "float" and (isinstance(value, bool) or not isinstance(value, int | float)):
            raise ConfigError(f"{source}: field 'jump.{key}' must be a number, got {value!r}")
        if kind == "int" and (isinstance(value, bool) or not isinstance(value, int)):
            raise ConfigError(f"{source}: field 'jump.{key}' must be an integer, got {value!r}")
        if kind == "bool" and not isinstance(value, bool):
            raise ConfigError(f"{source}: field 'jump.{key}' must be true or false, got {value!r}")
        if kind in ("str", "str | None") and not isinstance(value, str):
            raise ConfigError(f"{source}: field 'jump.{key}' must be a string, got {value!r}")
        if key == "perturbation":
            value = Perturbations.from_table(value, source)
        elif kind == "dict[str, bool]" and not isinstance(value, dict):
            raise ConfigError(f"{source}: field 'jump.{key}' must be a table, got {value!r}")
        kwargs[key] = float(value) if kind == "float" else value
    try:
        return JumpConfig(**kwargs)
    except ConfigError as e:
        raise ConfigError(f"{source}: {e}") from None


def load_jump_config(path: str | Path) -> JumpConfig:
    """Read the ``[jump]`` table of a TOML file."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"jump config '{path}' does not exist: expected a TOML file")
    try:
        raw = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"jump config '{path}' is not valid TOML: {e}") from None
    unknown = sorted(set(raw) - set(TABLES))
    if unknown:
        raise ConfigError(
            f"{path}: unknown table(s) {unknown}; a jump config has the tables {list(TABLES)}"
        )
    for name in TABLES:
        if not isinstance(raw.get(name, {}), dict):
            raise ConfigError(f"{path}: '{name}' must be a table [{name}]")
    table = dict(raw.get("jump", {}))
    for key in ("controller", "controller_switches", "wbc"):
        if key in table:
            raise ConfigError(
                f"{path}: 'jump.{key}' is set in the [wbc] table (profile = \"paper\" or "
                f'"armswing", and the extra-task switches by name)'
            )
    table.update(wbc_table_to_fields(raw.get("wbc", {}), str(path)))
    if "perturbation" in table:
        raise ConfigError(f"{path}: 'jump.perturbation' is set in its own table [perturbation]")
    if isinstance(table.get("planner"), dict):
        raise ConfigError(
            f"{path}: 'jump.planner' names the planner (one of {list(PLANNERS)}); its "
            "settings are set in their own table [planner]"
        )
    if "planner_overrides" in table:
        raise ConfigError(f"{path}: 'jump.planner_overrides' is set in its own table [planner]")
    if "planner" in raw:
        table["planner_overrides"] = dict(raw["planner"])
    if "perturbation" in raw:
        table["perturbation"] = Perturbations.from_table(raw["perturbation"], str(path))
    table.update(series_table_to_fields(raw.get("series", {}), str(path)))
    return jump_config_from_table(table, str(path))


TABLES = ("jump", "wbc", "perturbation", "series", "planner")
REPLAN_MODES = ("deterministic", "realtime")


def series_table_to_fields(table: dict[str, Any], source: str) -> dict[str, Any]:
    """The :class:`JumpConfig` fields of a TOML ``[series]`` table: ``count``, ``replan``
    and the per-jump targets ``[[series.jump]]`` (``height_m``, ``distance_m``)."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        if key == "count":
            out["jump_count"] = value
        elif key == "replan":
            out["replan_mode"] = value
        elif key == "jump":
            if not isinstance(value, list):
                raise ConfigError(
                    f"{source}: 'series.jump' must be an array of tables [[series.jump]]"
                )
            out["series_targets"] = tuple(value)
        else:
            raise ConfigError(
                f"{source}: unknown key 'series.{key}'; known keys are 'count', 'replan' and the "
                "array of tables [[series.jump]] (height_m, distance_m)"
            )
    return out


"""The tables of a jump config file."""


def wbc_table_to_fields(table: dict[str, Any], source: str) -> dict[str, Any]:
    """The :class:`JumpConfig` fields of a TOML ``[wbc]`` table.

    ``profile = "paper" | "armswing"`` names the controller profile; an extra-task switch of
    :data:`~armswing.wbc.profiles.EXTRA_TASKS` is set to true or false; the other keys are
    WBC settings (:mod:`armswing.wbc.overrides`: gains, weights, per-phase tables).
    """
    fields_out: dict[str, Any] = {}
    switches: dict[str, bool] = {}
    settings: dict[str, Any] = {}
    for key, value in table.items():
        if key == "profile":
            if value not in PROFILES:
                raise ConfigError(
                    f"{source}: 'wbc.profile' must be one of {list(PROFILES)}, got {value!r}"
                )
            fields_out["controller"] = value
        elif key in EXTRA_TASKS:
            if not isinstance(value, bool):
                raise ConfigError(f"{source}: 'wbc.{key}' must be true or false, got {value!r}")
            switches[key] = value
        elif key in WBC_SETTING_KEYS or key in CONTROLLER_PHASES:
            settings[key] = value
        else:
            raise ConfigError(
                f"{source}: unknown key 'wbc.{key}'; known keys are 'profile', the extra-task "
                f"switches {sorted(EXTRA_TASKS)}, the settings {sorted(WBC_SETTING_KEYS)} and "
                f"the per-phase tables {list(CONTROLLER_PHASES)}"
            )
    if switches:
        fields_out["controller_switches"] = switches
    if settings:
        fields_out["wbc"] = settings
    return fields_out


WBC_SETTING_KEYS = tuple(f.name for f in fields(WbcConfig))
"""The keys of :class:`~armswing.wbc.config.WbcConfig` a ``[wbc]`` table may set."""
