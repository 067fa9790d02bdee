"""Index conventions of a robot's centroidal quantities, shared by the controller and the
planner (the robot-derived F-SLIP quantities are in :mod:`armswing.fslip.params`)."""

from __future__ import annotations

PITCH = 1  # index of the pitch (y) axis in a 3-vector
ANGULAR_PITCH_ROW = 3 + PITCH  # row of the pitch angular momentum in a (6, nv) centroidal matrix
