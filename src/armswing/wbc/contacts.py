"""Contact geometry of one tick: forces at the sole corners of the feet in contact.

Each foot in contact carries one force per sole corner (``robot.config.corners_in_foot_m``,
where MuJoCo's contact spheres are), expressed in world axes: ``F = [f_1; ...; f_nc]``.
The generalised force of eq. (5) is ``J_s^T F`` with ``J_s`` the stacked corner point
Jacobians ``J_i = J_lin - [r_i]_x J_ang`` (``r_i`` the corner from the sole origin).
The contact condition uses each foot's 6D sole Jacobian (a rigid foot: 6 independent rows).
"""

from __future__ import annotations

import numba
import numpy as np

from armswing.robot.robot import Robot
from armswing.wbc.state import RobotState

ContactSet = tuple[bool, ...]
"""Which feet touch the ground, in the order of ``robot.foot_frame_ids`` (left, right)."""


@numba.njit(cache=True, nogil=True)
def corner_jacobians(
    foot_jacobians: np.ndarray,
    foot_rotations: np.ndarray,
    foot_positions: np.ndarray,
    corners: np.ndarray,
    out_jacobian: np.ndarray,
    out_positions: np.ndarray,
) -> None:
    """Point Jacobians of the sole corners: ``J_i = J_lin - [R c_i]x J_ang`` (world axes).

    Args:
        foot_jacobians: (n_feet, 6, nv) sole Jacobians, rows [linear; angular].
        foot_rotations: (n_feet, 3, 3) sole rotations to world.
        foot_positions: (n_feet, 3) sole origins in world [m].
        corners: (n_c, 3) corners in the sole frame [m].
        out_jacobian: (3 n_feet n_c, nv), written.
        out_positions: (n_feet n_c, 3) corners in world [m], written.
    """
    n_feet = foot_jacobians.shape[0]
    n_c = corners.shape[0]
    nv = foot_jacobians.shape[2]
    for f in range(n_feet):
        R = foot_rotations[f]
        J = foot_jacobians[f]
        for c in range(n_c):
            k = f * n_c + c
            r0 = R[0, 0] * corners[c, 0] + R[0, 1] * corners[c, 1] + R[0, 2] * corners[c, 2]
            r1 = R[1, 0] * corners[c, 0] + R[1, 1] * corners[c, 1] + R[1, 2] * corners[c, 2]
            r2 = R[2, 0] * corners[c, 0] + R[2, 1] * corners[c, 1] + R[2, 2] * corners[c, 2]
            out_positions[k, 0] = foot_positions[f, 0] + r0
            out_positions[k, 1] = foot_positions[f, 1] + r1
            out_positions[k, 2] = foot_positions[f, 2] + r2
            row = 3 * k
            for j in range(nv):
                wx, wy, wz = J[3, j], J[4, j], J[5, j]
                # v + w x r = v - r x w
                out_jacobian[row, j] = J[0, j] - (r1 * wz - r2 * wy)
                out_jacobian[row + 1, j] = J[1, j] - (r2 * wx - r0 * wz)
                out_jacobian[row + 2, j] = J[2, j] - (r0 * wy - r1 * wx)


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

    def __init__(self, robot: Robot, state: RobotState | None, contacts: ContactSet) -> None:
        self.robot = robot
        self.corners_in_foot_m = robot.config.corners_in_foot_m  # (n_c, 3)
        self.feet = [k for k, c in enumerate(contacts) if c]
        self._frame_ids = [robot.foot_frame_ids[k] for k in self.feet]
        n_feet = len(self.feet)
        self.n_forces = self.corners_in_foot_m.shape[0] * n_feet
        nv = robot.nv
        self.corner_jacobian = np.empty((3 * self.n_forces, nv))
        self.corner_positions_in_world_m = np.empty((self.n_forces, 3))
        self.foot_jacobian = np.empty((6 * n_feet, nv))
        self.foot_drift = np.empty(6 * n_feet)
        self.foot_velocity = np.empty(6 * n_feet)
        self._foot_jacobians = self.foot_jacobian.reshape(n_feet, 6, nv)  # a view
        self._foot_rotations = np.empty((n_feet, 3, 3))
        self._foot_positions = np.empty((n_feet, 3))
        if state is not None:
            self.update(state)

    def update(self, state: RobotState) -> ContactGeometry:
        """Recompute everything at ``state`` (same feet), in place; returns ``self``."""
        for i, fid in enumerate(self._frame_ids):
            placement = state.frame_placement_in_world(fid)
            self._foot_jacobians[i] = state.frame_jacobian_in_world(fid)
            self._foot_rotations[i] = placement.rotation
            self._foot_positions[i] = placement.translation
            self.foot_drift[6 * i : 6 * i + 6] = state.frame_drift_in_world(fid)
        if self._frame_ids:
            np.matmul(self.foot_jacobian, state.v, out=self.foot_velocity)
            # J_i = J_lin - [R c_i]x J_ang for every corner c_i (world axes).
            corner_jacobians(
                self._foot_jacobians,
                self._foot_rotations,
                self._foot_positions,
                self.corners_in_foot_m,
                self.corner_jacobian,
                self.corner_positions_in_world_m,
            )
        return self
