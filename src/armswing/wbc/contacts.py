"""Contact geometry of one tick: forces at the sole corners of the feet in contact.

Each foot in contact carries one force per sole corner (``robot.config.corners_in_foot_m``,
where MuJoCo's contact spheres are), expressed in world axes: ``F = [f_1; ...; f_nc]``.
The generalised force of eq. (5) is ``J_s^T F`` with ``J_s`` the stacked corner point
Jacobians ``J_i = J_lin - [r_i]_x J_ang`` (``r_i`` the corner from the sole origin).
The contact condition uses each foot's 6D sole Jacobian (a rigid foot: 6 independent rows).
"""

from __future__ import annotations

import numpy as np

from armswing.robot.robot import Robot
from armswing.wbc.state import RobotState

ContactSet = tuple[bool, ...]
"""Which feet touch the ground, in the order of ``robot.foot_frame_ids`` (left, right)."""


class ContactGeometry:
    """Corner Jacobians and foot Jacobians/drifts of the feet in contact at one state.

    Attributes:
        feet: Indices of the feet in contact.
        n_forces: Number of corner forces (4 per foot in contact).
        corner_jacobian: J_s (3 n_forces, nv), world axes.
        corner_positions_in_world_m: (n_forces, 3).
        foot_jacobian: Stacked 6D sole Jacobians (6 n_feet, nv), world axes.
        foot_drift: Stacked sole drifts Jdot v (6 n_feet,).
        foot_velocity: Stacked sole velocities J v (6 n_feet,).
    """

    def __init__(self, robot: Robot, state: RobotState, contacts: ContactSet) -> None:
        corners = robot.config.corners_in_foot_m  # (n_c, 3)
        n_c = corners.shape[0]
        self.feet = [k for k, c in enumerate(contacts) if c]
        self.n_forces = n_c * len(self.feet)
        nv = robot.nv
        self.corner_jacobian = np.empty((3 * self.n_forces, nv))
        self.corner_positions_in_world_m = np.empty((self.n_forces, 3))
        self.foot_jacobian = np.empty((6 * len(self.feet), nv))
        self.foot_drift = np.empty(6 * len(self.feet))
        self.foot_velocity = np.empty(6 * len(self.feet))
        if not self.feet:
            return
        corner_skews = _corner_skews(robot)  # [c_i]x, (n_c * 3, 3), constant
        for i, k in enumerate(self.feet):
            fid = robot.foot_frame_ids[k]
            J = state.frame_jacobian_in_world(fid)
            placement = state.frame_placement_in_world(fid)
            self.foot_jacobian[6 * i : 6 * i + 6] = J
            self.foot_drift[6 * i : 6 * i + 6] = state.frame_drift_in_world(fid)
            self.foot_velocity[6 * i : 6 * i + 6] = state.frame_velocity_in_world(fid)
            R = placement.rotation
            positions = self.corner_positions_in_world_m[n_c * i : n_c * (i + 1)]
            np.matmul(corners, R.T, out=positions)  # corner from sole origin, world axes
            positions += placement.translation
            # J_i = J_lin - [r_i]x J_ang with r_i = R c_i, so [r_i]x = R [c_i]x R^T:
            # all corners at once, (n_c, 3, nv).
            block = self.corner_jacobian[3 * n_c * i : 3 * n_c * (i + 1)].reshape(n_c, 3, nv)
            rotated = (corner_skews @ (R.T @ J[3:])).reshape(n_c, 3, nv)
            np.matmul(R, rotated, out=block)
            np.subtract(J[:3], block, out=block)


def _corner_skews(robot: Robot) -> np.ndarray:
    """Stacked skew matrices [c_i]x of the sole corners in the foot frame, (3 n_c, 3), cached."""
    cached = _CORNER_SKEWS.get(id(robot))
    if cached is None or cached[0] is not robot:
        corners = robot.config.corners_in_foot_m
        cached = (robot, _skew(corners).reshape(-1, 3))
        _CORNER_SKEWS[id(robot)] = cached
    return cached[1]


_CORNER_SKEWS: dict[int, tuple[Robot, np.ndarray]] = {}


def _skew(vectors: np.ndarray) -> np.ndarray:
    """Skew matrices [r]x of (n, 3) vectors, (n, 3, 3)."""
    out = np.zeros((vectors.shape[0], 3, 3))
    out[:, 0, 1], out[:, 0, 2] = -vectors[:, 2], vectors[:, 1]
    out[:, 1, 0], out[:, 1, 2] = vectors[:, 2], -vectors[:, 0]
    out[:, 2, 0], out[:, 2, 1] = -vectors[:, 1], vectors[:, 0]
    return out
