"""A finished run's metadata (``run.json``): what was run, and its result from the log
(docs/log-format.md names every field)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict
from typing import Any

import numpy as np

from armswing import __version__
from armswing.experiment.config import JumpConfig
from armswing.experiment.log import LogWriter
from armswing.experiment.phases import Phase
from armswing.experiment.status import landing_error_m, run_status
from armswing.planning import JumpPlan
from armswing.robot.robot import Robot
from armswing.wbc import CONTROLLER_PHASES, PhaseController
from armswing.wbc.profiles import ControllerProfile
from armswing.wbc.scaling import RobotScale


def run_metadata(
    cfg: JumpConfig,
    robot: Robot,
    plan: JumpPlan,
    profile: ControllerProfile,
    controllers: Mapping[str, PhaseController],
    robot_scale: RobotScale,
    standing_com: np.ndarray,
    t_jump_s: float,
    log: LogWriter,
    switches: dict[str, float | None],
    events: list[dict[str, Any]],
    fall: dict[str, Any] | None,
    end_reason: str,
    wall_s: float,
) -> dict[str, Any]:
    """The run's ``run.json``: its config, robot, controller, plan and events, and its
    result (height, distance, rest, status, ...) from the log; ``standing_com`` is the CoM
    at the reset and ``t_jump_s`` when the push-off's plan started."""
    com_z, com_x = log.column("com_z_m"), log.column("com_x_m")
    t = log.column("time_s")
    flight = switches[Phase.FLIGHT]
    airborne = t >= (flight if flight is not None else np.inf)
    height = float(com_z[airborne].max() - standing_com[2]) if airborne.any() else 0.0
    touchdown = switches[Phase.LANDING]
    rest = switches[Phase.REST]
    rest_row = int(np.searchsorted(t, rest)) if rest is not None else len(t) - 1
    takeoff = plan.takeoff_velocity_in_world_m_s
    com_y = log.column("com_y_m")
    target_m = float(sum(d for _, d in cfg.targets()))
    error_m = landing_error_m(
        (float(com_x[rest_row] - com_x[0]), float(com_y[rest_row] - com_y[0])), target_m
    )
    end_status = run_status(
        fall is not None, flight is not None, rest is not None, error_m, cfg.landing_tolerance_m
    )
    return {
        "armswing_version": __version__,
        "scenario": cfg.scenario,
        "config": cfg.to_dict(),
        "robot": robot.config.name,
        "robot_config": str(robot.config.source_path),
        "joint_names": list(robot.joint_names),
        "arm_joints": list(robot.config.arm_joints),
        "swing_joints": list(robot.config.swing_joints),
        "mass_kg": robot.mass_kg,
        "joint_limits_rad": {
            name: [float(lo), float(hi)]
            for name, lo, hi in zip(
                robot.joint_names,
                robot.position_lower_rad,
                robot.position_upper_rad,
                strict=True,
            )
        },
        "controller": {
            "profile": profile.name,
            "switches": profile.switches(),
            "tasks": {phase: list(controllers[phase].task_names) for phase in CONTROLLER_PHASES},
            "arm_joints_held": not cfg.arm_swing,
            "scale": {
                "mass_kg": robot_scale.mass_kg,
                "leg_length_m": robot_scale.leg_length_m,
                "frequency_ratio": robot_scale.frequency_ratio,
                "mass_ratio": robot_scale.mass_ratio,
            },
            "wbc": {
                phase: asdict(controllers[phase].phase_wbc.config) for phase in CONTROLLER_PHASES
            },
        },
        "com_height_standing_m": float(standing_com[2] - cfg.ground_height_m),
        "plan": {
            "planner": plan.planner,
            **plan.to_json(),
            "takeoff_vx_m_per_s": float(takeoff[0]),
            "takeoff_vz_m_per_s": float(takeoff[1]),
            "start_time_s": t_jump_s,
            "landing_duration_s": float(plan.end_s - plan.touchdown_s),
        },
        "events": events,
        "result": {
            "height_m": height,
            # d: CoM displacement from the initial rest to the final rest (the end of the
            # log if the robot never came to rest).
            "distance_m": float(com_x[rest_row] - com_x[0]),
            "time_to_rest_s": (rest - touchdown)
            if (rest is not None and touchdown is not None)
            else None,
            "fell": fall is not None,
            "fall": fall,
            "took_off": flight is not None,
            "end": end_reason,
            # The run's status (armswing.experiment.status): fell > no_takeoff >
            # not_at_rest > off_target > ok.
            "status": end_status,
            "target_distance_m": target_m,
            "landing_error_m": error_m,
            "landing_tolerance_m": cfg.landing_tolerance_m,
            "phase_switch_times_s": switches,
            "qp_fallbacks": int(log.column("fallback").sum()),
            "torso_bound_ticks": sum(
                c.torso_bound.active_ticks
                for c in {id(c): c for c in controllers.values()}.values()
                if c.torso_bound is not None
            ),
            "ticks": log.n,
            "simulated_s": float(t[-1]),
            "wall_s": wall_s,
            "real_time_factor": float(t[-1] / wall_s) if wall_s > 0 else None,
        },
    }
