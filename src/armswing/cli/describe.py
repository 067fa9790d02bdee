"""A human-readable summary of a :class:`~armswing.robot.robot.Robot` (``armswing robot info``)."""

from __future__ import annotations

from armswing.fslip.params import fslip_quantities
from armswing.robot.info import BASE_NV
from armswing.robot.robot import Robot


def describe_robot(robot: Robot) -> str:
    """Degrees of freedom, masses, per-joint limits and the F-SLIP quantities, as text."""
    fq = fslip_quantities(robot)
    lines = [
        f"robot: {robot.config.name} ({robot.config.model_path.name})",
        f"degrees of freedom: {robot.nv} DoF ({BASE_NV} + {robot.nu})",
        f"total mass: {robot.mass_kg:.3f} kg",
        f"arm mass: {fq.arm_mass_kg:.3f} kg ({100.0 * fq.arm_mass_kg / robot.mass_kg:.1f} % of total)",
        "",
        f"{'joint':<24}{'lower [rad]':>12}{'upper [rad]':>12}{'torque [N m]':>14}"
        f"{'speed [rad/s]':>15}{'armature [kg m2]':>18}",
    ]
    for i, name in enumerate(robot.joint_names):
        tag = " (arm)" if robot.arm_mask[i] else ""
        lines.append(
            f"{name + tag:<24}{robot.position_lower_rad[i]:>12.3f}{robot.position_upper_rad[i]:>12.3f}"
            f"{robot.limits.torque_nm[i]:>14.1f}{robot.limits.speed_rad_s[i]:>15.1f}"
            f"{robot.model.armature[BASE_NV + i]:>18.4f}"
        )
    lines += [
        f"torque-speed: peak torque up to {robot.limits.torque_speed_knee:.0%} of no-load speed, "
        "then linear to zero",
        "",
        "F-SLIP quantities (paper sec. II-A):",
        f"  total mass m: {fq.mass_kg:.3f} kg",
        f"  leg length r, standing: {fq.leg_length_standing_m:.4f} m",
        f"  leg length r, crouch: {fq.leg_length_crouch_m:.4f} m",
        f"  leg length r, extended: {fq.leg_length_extended_m:.4f} m",
        f"  CoM height, standing: {fq.com_height_standing_m:.4f} m",
        f"  arms' pitch inertia about the CoM, standing: "
        f"{fq.arms_pitch_inertia_about_com_kg_m2:.4f} kg m^2",
        f"  flywheel inertia I (centroidal pitch momentum per unit swing rate): "
        f"{fq.flywheel_inertia_kg_m2:.4f} kg m^2",
        f"  flywheel acceleration limit: {fq.flywheel_acceleration_limit_rad_s2:.1f} rad/s^2, "
        f"torque limit: {fq.flywheel_torque_limit_nm:.2f} N m, "
        f"rate limit: {fq.flywheel_rate_limit_rad_s:.1f} rad/s",
    ]
    return "\n".join(lines)
