"""Index conventions of a robot's centroidal quantities, shared by the controller and the
planner (the robot-derived F-SLIP quantities are in :mod:`armswing.fslip.params`), and the
layout of Pinocchio's free-flyer configuration ``q`` and velocity ``v``.

A free-flyer robot with ``nu`` actuated joints has ``q`` of size ``BASE_NQ + nu``::

    q = [base position (3) | base quaternion x, y, z, w (4) | joint angles (nu)]

and ``v`` of size ``BASE_NV + nu``::

    v = [base linear velocity (3) | base angular velocity (3) | joint velocities (nu)]

Following Pinocchio's free-flyer joint, the base position is in the world frame [m] and the
quaternion is the base orientation in world; both base velocities are in the base frame
([m/s], [rad/s]). Joint angles are in [rad] and joint velocities in [rad/s]. The rows and
columns of ``v``-sized matrices (mass matrix, Jacobians) and the model's per-velocity arrays
(``effortLimit``, ``velocityLimit``, ``armature``) follow ``v``; the model's per-configuration
arrays (``lowerPositionLimit``, ``upperPositionLimit``) follow ``q``.
"""

from __future__ import annotations

PITCH = 1  # index of the pitch (y) axis in a 3-vector
ANGULAR_PITCH_ROW = 3 + PITCH  # row of the pitch angular momentum in a (6, nv) centroidal matrix
ANGULAR_ROWS = slice(3, 6)  # rows of the angular momentum (x, y, z) in a centroidal matrix
ANGULAR_ROLL_ROW, ANGULAR_YAW_ROW = 3, 5  # rows of the roll (x) and yaw (z) angular momentum

BASE_NQ = 7
"""Size of the free-flyer part of ``q``: position 3 [m] + quaternion (x, y, z, w) 4."""

BASE_NV = 6
"""Size of the free-flyer part of ``v``: linear 3 [m/s] + angular 3 [rad/s], base frame."""

BASE_POSITION_Q = slice(0, 3)
"""Base position in ``q``: x, y, z in world [m]."""

BASE_QUATERNION_Q = slice(3, BASE_NQ)
"""Base orientation in ``q``: unit quaternion x, y, z, w (base to world)."""

BASE_Q = slice(0, BASE_NQ)
"""The free-flyer part of ``q``: position then quaternion."""

JOINTS_Q = slice(BASE_NQ, None)
"""The joint angles in ``q`` [rad], in the model's joint order."""

BASE_LINEAR_V = slice(0, 3)
"""Base linear velocity in ``v``, in the base frame [m/s]."""

BASE_ANGULAR_V = slice(3, BASE_NV)
"""Base angular velocity in ``v``, in the base frame [rad/s]."""

BASE_V = slice(0, BASE_NV)
"""The free-flyer part of ``v``: linear then angular velocity."""

JOINTS_V = slice(BASE_NV, None)
"""The joint velocities in ``v`` [rad/s] (and the joint rows/columns of ``v``-sized arrays)."""
