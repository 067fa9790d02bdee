"""The legs' speed and torque-speed limits along their extension, as the planner reads them
(docs/paper-notes.md, "Leg speed limits in the plan"); computed from a robot by
:func:`armswing.fslip.params.leg_speed_limits`, carried by
:class:`~armswing.fslip.params.FslipParams`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LegJointSpeedLimit:
    """One leg joint's speed and torque-speed limit, seen along the leg's extension path.

    Along the path from the crouch to the extended posture (every joint moving linearly
    with the path coordinate ``s`` in [0, 1]), the joint turns at ``path_rate_rad * s_dot``
    and holds ``a(r) F`` of the leg force F (:class:`LegSpeedLimits`).

    Attributes:
        name: The joint (its left and right copies share one entry).
        path_rate_rad: ``|q_extended - q_crouch|`` [rad]: joint speed per unit ``s_dot``.
        no_load_speed_rad_s: Speed at which the joint's available torque falls to zero.
        peak_torque_nm: Peak torque.
        torque_speed_knee: Fraction of the no-load speed up to which the peak torque is
            available (docs/robot.md, "Actuators").
        torque_per_force_poly: ``a(r)`` [N m / N], the joint torque per unit leg force, as
            polynomial coefficients in the leg length r (highest power first, numpy order).
    """

    name: str
    path_rate_rad: float
    no_load_speed_rad_s: float
    peak_torque_nm: float
    torque_speed_knee: float
    torque_per_force_poly: tuple[float, ...]


@dataclass(frozen=True)
class LegSpeedLimits:
    """How fast the leg can extend and push (docs/paper-notes.md, "Leg speed limits").

    The leg length r grows along the posture path at ``dr/ds = rho(r)``; a joint with
    path rate ``c`` turns at ``w = c r_dot / rho(r)``. Its speed limit bounds the leg's
    extension rate, ``|r_dot| <= w0 rho(r) / c`` (for a two-segment leg of segment length
    l and knee angle k, ``rho = l sin(k/2) dk/ds``: the ``dr/dt = l sin(k/2) dk/dt`` of
    docs/robot.md), and its torque-speed curve bounds the leg force at speed,
    ``a(r) F <= tau_peak (w0 - w) / (w0 (1 - knee))``.

    Attributes:
        extension_rate_poly: ``rho(r)`` [m], polynomial coefficients in r (numpy order).
        joints: One :class:`LegJointSpeedLimit` per leg joint that moves along the path.
        fit_error: Largest relative error of the polynomial fits over the path.
    """

    extension_rate_poly: tuple[float, ...]
    joints: tuple[LegJointSpeedLimit, ...]
    fit_error: float = 0.0

    def extension_rate_m(self, leg_length_m: float | np.ndarray) -> np.ndarray:
        """``rho(r) = dr/ds`` [m] at leg lengths r."""
        return np.asarray(np.polyval(self.extension_rate_poly, leg_length_m), dtype=float)

    def max_extension_rate_m_s(
        self, leg_length_m: float | np.ndarray, speed_fraction: float = 1.0
    ) -> np.ndarray:
        """Largest ``|r_dot|`` [m/s] the joints' speed limits allow at leg lengths r (with no
        load), each no-load speed taken times ``speed_fraction``."""
        rho = self.extension_rate_m(leg_length_m)
        rate = min(j.no_load_speed_rad_s / j.path_rate_rad for j in self.joints)
        return np.asarray(speed_fraction * rate * rho, dtype=float)

    @classmethod
    def from_json(cls, data: dict[str, object]) -> LegSpeedLimits:
        joints = data["joints"]
        assert isinstance(joints, list | tuple)
        return cls(
            extension_rate_poly=tuple(float(v) for v in data["extension_rate_poly"]),  # type: ignore[attr-defined]
            joints=tuple(
                LegJointSpeedLimit(
                    name=str(j["name"]),
                    path_rate_rad=float(j["path_rate_rad"]),
                    no_load_speed_rad_s=float(j["no_load_speed_rad_s"]),
                    peak_torque_nm=float(j["peak_torque_nm"]),
                    torque_speed_knee=float(j["torque_speed_knee"]),
                    torque_per_force_poly=tuple(float(v) for v in j["torque_per_force_poly"]),
                )
                for j in joints
            ),
            fit_error=float(data.get("fit_error", 0.0)),  # type: ignore[arg-type]
        )


__all__ = ["LegJointSpeedLimit", "LegSpeedLimits"]
