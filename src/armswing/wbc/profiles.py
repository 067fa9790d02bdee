"""Controller profiles: which tasks each phase's QP holds, and with which weights.

A profile is data, not code: every phase controller is the same
:class:`~armswing.wbc.controllers.PhaseController` built from a :class:`PhaseWbc` (a task
list and a :class:`~armswing.wbc.config.WbcConfig`), so two profiles differ only in their
task lists and weights.

``paper``: exactly the tasks of the paper's sec. IV,

=========  ==============================================  ===========
phase      tasks                                           costs
=========  ==============================================  ===========
jumping    CoM (17-19) + pitch momentum rate to 0 (20-21)  (22), (23)
flight     foot trajectory (24-26) + foot level (27-29)    (30), (31)
landing    CoM (17-19) + torso level (32-34)               (35), (36)
=========  ==============================================  ===========

and nothing else but the regularisation a strictly convex QP needs (``|qdd|^2``, ``|F|^2``,
``|tau|^2``, each at least 100 times lighter than every task: :func:`regularisation_ratio`).

``armswing``: the paper's tasks plus named extras (:data:`EXTRA_TASKS`), each a switch of
:class:`ControllerProfile` (docs/paper-notes.md, "Controller profiles", says why each
exists and what it changes).

Before the jump (stand, crouch, settle) both profiles use the same standing controller,
CoM + torso level + posture: the paper does not describe that part, and it is not measured.
"""

from __future__ import annotations

import functools
import tomllib
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

from armswing.errors import ConfigError
from armswing.wbc.config import WbcConfig
from armswing.wbc.config_table import apply_table

CONTROLLER_PHASES = ("stand", "jumping", "flight", "landing")
"""The phases with a controller of their own (crouch and settle use ``stand``'s)."""

TASK_NAMES = (
    "com",
    "pitch_momentum",
    "feet",
    "foot_level",
    "torso_level",
    "posture",
    "torso_bound",
    "angular_momentum",
    "joint_trajectory",
)
"""Task names a :class:`PhaseWbc` may list (``feet`` and ``foot_level``: one task per foot)."""

PAPER_TASKS: dict[str, tuple[str, ...]] = {
    "jumping": ("com", "pitch_momentum"),
    "flight": ("feet", "foot_level"),
    "landing": ("com", "torso_level"),
}
"""The paper's task list per jump phase (sec. IV, costs 22-23, 30-31, 35-36)."""

STANDING_TASKS = ("com", "torso_level", "posture")
"""Before the jump, in both profiles (not in the paper)."""

EXTRA_TASKS: dict[str, str] = {
    "push_off_posture": "posture task in the jumping phase (weight 1e-3)",
    "push_off_torso_bound": "torso pitch bound in the jumping phase (a torso-level task "
    "beyond |pitch| 0.35 rad)",
    "flight_torso_level": "torso-level task in the flight phase (weight 10)",
    "flight_posture": "posture task in the flight phase",
    "landing_posture": "posture task in the landing phase",
    "landing_pitch_momentum": "pitch-momentum-rate task (to 0) in the landing phase",
    "flywheel_tracking_jumping": "planned flywheel momentum tracked in the jumping phase",
    "flywheel_tracking_landing": "planned flywheel momentum tracked in the landing phase",
}
"""The ``armswing`` profile's extras beyond the paper, by switch name."""

PROFILES = ("paper", "armswing")

PHASE_SETTINGS_FILE = Path(__file__).with_name("phases.toml")
"""The per-phase settings the profiles apply on top of :class:`WbcConfig` (a TOML file
shipped with the package; its comments say what each is for)."""


@functools.cache
def phase_settings() -> dict[str, dict[str, Any]]:
    """The tables of :data:`PHASE_SETTINGS_FILE`: ``jumping``, ``flight``,
    ``flywheel_tracking``, each a partial :class:`WbcConfig` table."""
    return tomllib.loads(PHASE_SETTINGS_FILE.read_text())


def with_phase_settings(cfg: WbcConfig, table: str) -> WbcConfig:
    """``cfg`` with the settings of table ``table`` of :data:`PHASE_SETTINGS_FILE`."""
    return apply_table(cfg, phase_settings()[table], f"{PHASE_SETTINGS_FILE.name}:{table}")


@dataclass(frozen=True)
class PhaseWbc:
    """The controller of one phase: its tasks, weights and gains.

    Attributes:
        phase: One of :data:`CONTROLLER_PHASES`.
        tasks: Task names from :data:`TASK_NAMES`, in the order they enter the QP.
        config: Weights and gains of those tasks, the regularisation and the constraints.
        track_planned_flywheel: The pitch-momentum task's reference is the planned flywheel
            torque and momentum (eq. 3) instead of the paper's 0 (eq. 21).
    """

    phase: str
    tasks: tuple[str, ...]
    config: WbcConfig
    track_planned_flywheel: bool = False

    def __post_init__(self) -> None:
        unknown = [t for t in self.tasks if t not in TASK_NAMES]
        if unknown:
            raise ConfigError(
                f"phase '{self.phase}': unknown task(s) {unknown}; known tasks are {TASK_NAMES}"
            )
        if self.track_planned_flywheel and "pitch_momentum" not in self.tasks:
            raise ConfigError(
                f"phase '{self.phase}': tracking the planned flywheel needs the "
                "'pitch_momentum' task in its task list"
            )


@dataclass(frozen=True)
class ControllerProfile:
    """Which extra tasks (beyond the paper's) the jump's controllers hold.

    Build one with :meth:`named` (``"paper"``: every switch off; ``"armswing"``: this
    project's controller); each attribute but ``name`` is a switch of :data:`EXTRA_TASKS`.
    """

    name: str = "armswing"
    push_off_posture: bool = True
    push_off_torso_bound: bool = True
    flight_torso_level: bool = True
    flight_posture: bool = True
    landing_posture: bool = True
    landing_pitch_momentum: bool = False
    flywheel_tracking_jumping: bool = False
    flywheel_tracking_landing: bool = False

    @classmethod
    def named(cls, name: str) -> ControllerProfile:
        """The profile ``"paper"`` or ``"armswing"``."""
        if name == "paper":
            return cls(name="paper", **dict.fromkeys(EXTRA_TASKS, False))
        if name == "armswing":
            return cls()
        raise ConfigError(f"unknown controller profile {name!r}: expected one of {PROFILES}")

    def switches(self) -> dict[str, bool]:
        """The extra-task switches by name."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "name"}

    def with_switches(self, **switches: bool) -> ControllerProfile:
        """This profile with some switches changed (names of :data:`EXTRA_TASKS`)."""
        unknown = sorted(set(switches) - set(EXTRA_TASKS))
        if unknown:
            raise ConfigError(
                f"unknown controller switch(es) {unknown}; known switches are {sorted(EXTRA_TASKS)}"
            )
        return replace(self, **switches)  # type: ignore[arg-type]  # names checked above

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def phase(self, phase: str, base: WbcConfig | None = None) -> PhaseWbc:
        """The controller of ``phase`` (one of :data:`CONTROLLER_PHASES`) under this profile.

        ``base`` gives the weights and gains (default :class:`WbcConfig`); the phase's own
        settings (:data:`PHASE_SETTINGS_FILE`) are applied on top: in the jumping phase the
        joint-limit horizon and the push-off posture weight in both profiles (the horizon is
        a constraint, docs/paper-notes.md "Push-off regularisation"), and each switch adds
        its task with its weight.
        """
        cfg = base or WbcConfig()
        if phase == "stand":
            return PhaseWbc(phase, STANDING_TASKS, cfg)
        if phase == "jumping":
            tasks = PAPER_TASKS["jumping"] + (("posture",) if self.push_off_posture else ())
            tasks += ("torso_bound",) if self.push_off_torso_bound else ()
            cfg = with_phase_settings(cfg, "jumping")
            tracking = self.flywheel_tracking_jumping
            return PhaseWbc(phase, tasks, _tracking(cfg, tracking), tracking)
        if phase == "flight":
            tasks = PAPER_TASKS["flight"]
            if self.flight_torso_level:
                tasks += ("torso_level",)
                cfg = with_phase_settings(cfg, "flight")
            if self.flight_posture:
                tasks += ("posture",)
            return PhaseWbc(phase, tasks, cfg)
        if phase == "landing":
            tasks = PAPER_TASKS["landing"]
            if self.landing_posture:
                tasks += ("posture",)
            tracking = self.flywheel_tracking_landing
            if self.landing_pitch_momentum or tracking:
                tasks += ("pitch_momentum",)
            return PhaseWbc(phase, tasks, _tracking(cfg, tracking), tracking)
        raise ConfigError(
            f"unknown controller phase {phase!r}: expected one of {CONTROLLER_PHASES}"
        )


WHOLE_BODY_SWAPS = {"pitch_momentum": "angular_momentum", "posture": "joint_trajectory"}
"""The tasks a whole-body plan's references replace (:func:`whole_body_tracking`)."""


def whole_body_tracking(phase: PhaseWbc) -> PhaseWbc:
    """A jump phase's controller made to track a whole-body plan (not in the paper).

    The plan gives what the F-SLIP plan cannot: the centroidal angular momentum about every
    axis and every joint's trajectory. In the push-off the pitch-momentum task becomes the
    angular-momentum task (the plan's momentum and rate, corrected at ``kd``) and the
    posture task the joint-trajectory task (the plan's joints with their velocities and
    accelerations as feed-forward), light beside the CoM task (``whole_body_jumping`` of
    :data:`PHASE_SETTINGS_FILE`); in flight the joint-trajectory task is added. The CoM task
    tracks the plan's CoM with its velocity and acceleration, which is the linear
    centroidal momentum and its rate (``p = m cdot``). The landing keeps the profile's own
    controller, the paper's CoM and torso-level tasks (with the posture task at the plan's
    joints): holding the plan's momentum and joints through the touch-down's impact let the
    minibiped's torso drift to 1 rad and fall, where the paper's landing controller comes to
    rest. Standing is unchanged (docs/paper-notes.md, "Tracking a whole-body plan in closed
    loop").
    """
    if phase.phase not in ("jumping", "flight"):
        return phase
    tasks = tuple(WHOLE_BODY_SWAPS.get(t, t) for t in phase.tasks)
    wanted = ("joint_trajectory",) if phase.phase == "flight" else tuple(WHOLE_BODY_SWAPS.values())
    tasks += tuple(t for t in wanted if t not in tasks)
    cfg = phase.config
    if phase.phase == "jumping":
        cfg = with_phase_settings(cfg, "whole_body_jumping")
    return replace(phase, tasks=tasks, config=cfg, track_planned_flywheel=False)


def _tracking(cfg: WbcConfig, on: bool) -> WbcConfig:
    """With tracking on, the pitch-momentum task also corrects the momentum error (kd)."""
    if not on:
        return cfg
    return with_phase_settings(cfg, "flywheel_tracking")


def regularisation_ratio(phase: PhaseWbc) -> float:
    """The largest regularisation weight over the smallest task weight of a phase.

    The paper's QP needs regularisation only to be strictly convex; with this ratio at most
    1e-2 it is at least 100 times lighter than every task.
    """
    cfg = phase.config
    weights = {
        "com": cfg.com.weight,
        "pitch_momentum": cfg.pitch_momentum.weight,
        "feet": cfg.foot.weight,
        "foot_level": cfg.foot_level.weight,
        "torso_level": cfg.torso_level.weight,
        "posture": cfg.posture.weight,
        "torso_bound": cfg.torso_bound.weight,
        "angular_momentum": cfg.angular_momentum.weight,
        "joint_trajectory": cfg.joint_trajectory.weight,
    }
    lightest = min(weights[t] for t in phase.tasks)
    heaviest_regularisation = max(
        cfg.acceleration_regularisation, cfg.force_regularisation, cfg.torque_regularisation
    )
    return heaviest_regularisation / lightest


__all__ = [
    "CONTROLLER_PHASES",
    "EXTRA_TASKS",
    "PAPER_TASKS",
    "PROFILES",
    "TASK_NAMES",
    "ControllerProfile",
    "PhaseWbc",
    "regularisation_ratio",
    "whole_body_tracking",
]
