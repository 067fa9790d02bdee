"""One robot state per control tick: kinematics and dynamics computed once, read by every task.

Conventions (Pinocchio, see :mod:`armswing.robot.robot`): ``q = [p, quat xyzw, joints]``,
``v = [v_base_in_base, omega_base_in_base, joint rates]``. Every Jacobian and drift term
given here is expressed in the world frame at the point named (Pinocchio's
``LOCAL_WORLD_ALIGNED``), so that ``J v`` is the world velocity and ``J a + drift`` the world
(classical) acceleration for any generalised acceleration ``a``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import numba
import numpy as np
import pinocchio as pin

from armswing.errors import SimulationError
from armswing.robot.info import JOINTS_Q, JOINTS_V
from armswing.robot.robot import Robot

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class _DataView:
    """Exposes memory of a ``pinocchio.Data`` (an array interface) while keeping that data
    alive: Pinocchio's own views of its members do not (their base is None), so one kept
    past its state would read freed memory."""

    def __init__(self, interface: dict[str, Any], data: pin.Data) -> None:
        self.__array_interface__ = interface
        self.data = data


def data_view(view: np.ndarray, data: pin.Data) -> np.ndarray:
    """``view`` (an array of ``data``'s members) as an array that keeps ``data`` alive."""
    return np.asarray(_DataView(view.__array_interface__, data))


@numba.njit(cache=True, nogil=True)
def all_finite(q: np.ndarray, v: np.ndarray) -> bool:
    """Whether every entry of q and v is finite (no NaN, no inf)."""
    return bool(np.isfinite(q).all() and np.isfinite(v).all())


_SE3_DOUBLES = 12
"""An ``SE3`` of ``data.oMf`` in memory: its rotation (column-major), then its translation."""


def placement_rows(data: pin.Data) -> np.ndarray | None:
    """``data.oMf`` as one (n_frames, 12) array over its storage (each row a frame's
    rotation, column-major, then its translation), that keeps ``data`` alive; None where
    the frames' placements are not laid out so (then they are read one by one).

    Pinocchio sizes ``oMf`` once, when the data is made, so the view follows every
    ``updateFramePlacements`` without a copy: the compiled tick copies the placements it
    needs from it, instead of building each frame's ``homogeneous`` matrix in Python.
    """
    frames = data.oMf
    n = len(frames)
    row_bytes = 8 * _SE3_DOUBLES
    base = frames[0].rotation.__array_interface__["data"][0]
    for i in range(n):
        rotation = frames[i].rotation.__array_interface__
        translation = frames[i].translation.__array_interface__
        laid_out = (
            rotation["data"][0] == base + i * row_bytes
            and rotation["strides"] == (8, 24)
            and translation["data"][0] == base + i * row_bytes + 72
        )
        if not laid_out:
            return None
    interface = {
        "data": (base, False),
        "shape": (n, _SE3_DOUBLES),
        "strides": (row_bytes, 8),
        "typestr": "<f8",
        "version": 3,
    }
    return np.asarray(_DataView(interface, data))


@numba.njit(cache=True, nogil=True)
def frames_in_world(
    joint_jacobians: np.ndarray,
    placement_rows: np.ndarray,
    frame_ids: np.ndarray,
    supports: np.ndarray,
    slots: np.ndarray,
    placements: np.ndarray,
    jacobians: np.ndarray,
) -> None:
    """Frames' placements (4, 4) and Jacobians (6, nv) in world (``LOCAL_WORLD_ALIGNED``),
    into ``placements[i]`` and ``jacobians[i]`` for each index i of ``slots``, frame
    ``frame_ids[i]``.

    The placement is ``oMf``'s ``homogeneous`` matrix, copied from its row of
    ``placement_rows`` (:func:`placement_rows`); the Jacobian is computed from the joint
    Jacobians ``data.J`` (6, nv) as Pinocchio's ``getFrameJacobian`` does: each column j of
    the frame's supporting joints (``supports`` (n, nv)) is ``J_j`` with its linear part
    moved to the frame's origin p, ``v - p x w`` (the cross product's terms as Eigen's
    ``cross``, in that order), the other columns zero."""
    nv = joint_jacobians.shape[1]
    for s in range(slots.shape[0]):
        i = slots[s]
        row = placement_rows[frame_ids[i]]
        placement = placements[i]
        for r in range(3):
            for c in range(3):
                placement[r, c] = row[3 * c + r]
            placement[r, 3] = row[9 + r]
            placement[3, r] = 0.0
        placement[3, 3] = 1.0
        px, py, pz = placement[0, 3], placement[1, 3], placement[2, 3]
        out = jacobians[i]
        for j in range(nv):
            if supports[i, j]:
                wx, wy, wz = joint_jacobians[3, j], joint_jacobians[4, j], joint_jacobians[5, j]
                out[0, j] = joint_jacobians[0, j] - (py * wz - pz * wy)
                out[1, j] = joint_jacobians[1, j] - (pz * wx - px * wz)
                out[2, j] = joint_jacobians[2, j] - (px * wy - py * wx)
                out[3, j] = wx
                out[4, j] = wy
                out[5, j] = wz
            else:
                for r in range(6):
                    out[r, j] = 0.0


class FrameSlots(NamedTuple):
    """Which frames a compiled fill writes (:meth:`RobotState.fill_frames`), in the forms
    its two halves read: the Python loop over Pinocchio's drifts and the compiled copy."""

    indices: list[int]
    """The indices written (into the frame arrays and of the frame ids)."""
    slots: np.ndarray
    """The same (n,), ``np.intp``."""
    frame_ids: np.ndarray
    """Every frame id of the arrays (n_frames,), ``np.intp``."""

    @classmethod
    def of(cls, frame_ids: Sequence[int], indices: Sequence[int]) -> FrameSlots:
        return cls(
            list(indices), np.array(indices, dtype=np.intp), np.array(frame_ids, dtype=np.intp)
        )


class RobotState:
    """Kinematics and dynamics of a :class:`Robot` at one ``(q, v)``.

    Built once per tick with :meth:`update`; tasks and constraints only read it. It owns its
    own ``pinocchio.Data`` so that several states (or the robot's own data) never mix.

    Attributes:
        robot: The robot.
        q: Configuration (nq,).
        v: Generalised velocity (nv,).
        mass_matrix: M(q) of eq. (5) incl. armature, (nv, nv). Like ``nonlinear_effects``,
            ``centroidal_momentum_matrix`` and the Jacobians, a view into the state's
            Pinocchio data, overwritten by the next :meth:`update` (copy what must outlive
            the tick); ``q``, ``v`` and the CoM are new arrays each update.
        nonlinear_effects: V(q, v) + G(q) of eq. (5), (nv,).
        com_position_in_world_m: (3,).
        com_velocity_in_world_m_s: (3,).
        com_jacobian_in_world: J_p of eq. (17), (3, nv).
        com_drift_in_world_m_s2: Jdot_p v of eq. (18), (3,).
        centroidal_momentum_matrix: A_g (6, nv), rows [linear; angular] about the CoM in
            world axes; its pitch (y) angular row is A_r of eq. (20).
        centroidal_momentum: h_g = A_g v, (6,) [N s; N m s].
        centroidal_drift: Adot_g v, (6,).
        inverse_mass_1_kg: 1 / m [1/kg], the factor of the CoM velocity and Jacobian.
    """

    def __init__(self, robot: Robot, q: np.ndarray | None = None, v: np.ndarray | None = None):
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.q = pin.neutral(robot.model)
        self.v = np.zeros(robot.nv)
        self._frames: dict[int, tuple[np.ndarray, np.ndarray, pin.SE3]] = {}
        self._velocities: dict[int, np.ndarray] = {}
        self._rotations: dict[int, np.ndarray] = {}
        self._derived: dict[str, np.ndarray] = {}
        self._shapes = ((robot.model.nq,), (robot.model.nv,))
        self._inverse_mass = self.inverse_mass_1_kg = 1.0 / robot.mass_kg
        # Views into the data that computeAllTerms overwrites (no copy is made of them),
        # each keeping the data alive.
        data = self.data
        self._Ag, self._dAg = data_view(data.Ag, data), data_view(data.dAg, data)
        self.centroidal_momentum_matrix = self._Ag  # (6, nv)
        self.mass_matrix = data_view(data.M, data)  # symmetric (computeAllTerms fills both)
        self.nonlinear_effects = data_view(data.nle, data)
        self._oMf = data.oMf
        self._placement_rows = placement_rows(data)
        self._placements: dict[int, pin.SE3] = {}  # references into oMf, kept
        self._J, self._dJ = data_view(data.J, data), data_view(data.dJ, data)
        self._com = data_view(data.com[0], data)
        if q is not None:
            self.update(q, np.zeros(robot.nv) if v is None else v)

    def update(self, q: np.ndarray, v: np.ndarray) -> RobotState:
        """Recompute everything at ``(q, v)``; returns ``self``.

        One ``computeAllTerms`` (M incl. armature and h of eq. 5, A_g and Adot_g, CoM, joint
        placements, velocities and zero-acceleration terms used as drifts, joint Jacobians),
        then ``updateFramePlacements``: the same quantities as ``dccrba``, ``crba``,
        ``nonLinearEffects``, ``forwardKinematics(q, v, 0)`` and ``computeJointJacobians``
        called one by one, in one pass over the model.
        """
        model, data = self.model, self.data
        if (q.shape, v.shape) != self._shapes:
            raise SimulationError(
                f"state (q, v) must have shapes ({model.nq},), ({model.nv},); got {q.shape}, {v.shape}"
            )
        if not all_finite(q, v):
            raise SimulationError("state (q, v) is not finite: the simulation diverged")
        self.q = q = np.array(q, dtype=float)
        self.v = v = np.array(v, dtype=float)
        pin.computeAllTerms(model, data, q, v)
        pin.updateFramePlacements(model, data)
        self.com_position_in_world_m = self._com.copy()
        # Derived on first use (the compiled tick reads A_g and Adot_g directly).
        self._derived.clear()
        self._frames.clear()
        self._velocities.clear()
        return self

    # --------------------------------------------------------------- centroidal
    # ``A.dot(v)``: the same BLAS matrix-vector product as ``A @ v`` (the same bits,
    # tests/wbc/test_state_views.py), without matmul's dispatch, twice a tick.
    @property
    def centroidal_momentum(self) -> np.ndarray:
        """h_g = A_g v (6,) [N s; N m s]."""
        h = self._derived.get("h")
        if h is None:
            h = self._derived["h"] = self._Ag.dot(self.v)
        return h

    @property
    def centroidal_drift(self) -> np.ndarray:
        """Adot_g v (6,)."""
        d = self._derived.get("dh")
        if d is None:
            d = self._derived["dh"] = self._dAg.dot(self.v)
        return d

    @property
    def com_jacobian_in_world(self) -> np.ndarray:
        """J_p of eq. (17) (3, nv): the linear rows of A_g over the mass."""
        J = self._derived.get("Jp")
        if J is None:
            J = self._derived["Jp"] = self._Ag[:3] * self._inverse_mass
        return J

    @property
    def com_velocity_in_world_m_s(self) -> np.ndarray:
        """CoM velocity (3,) [m/s]."""
        vel = self._derived.get("vcom")
        if vel is None:
            vel = self._derived["vcom"] = self.centroidal_momentum[:3] * self._inverse_mass
        return vel

    @property
    def com_drift_in_world_m_s2(self) -> np.ndarray:
        """Jdot_p v of eq. (18) (3,) [m/s^2]."""
        return self.centroidal_drift[:3] * self._inverse_mass

    # ------------------------------------------------------------------ frames
    def _frame(self, frame_id: int) -> tuple[np.ndarray, np.ndarray, pin.SE3]:
        cached = self._frames.get(frame_id)
        if cached is None:
            jac = pin.getFrameJacobian(self.model, self.data, frame_id, _LWA)  # (6, nv)
            acc = pin.getFrameClassicalAcceleration(self.model, self.data, frame_id, _LWA)
            cached = (jac, np.array(acc.vector), self.data.oMf[frame_id])  # [linear; angular]
            self._frames[frame_id] = cached
        return cached

    def fill_frames(
        self,
        frame_ids: list[int],
        jacobians: np.ndarray,
        drifts: np.ndarray,
        placements: np.ndarray,
        slots: list[int] | FrameSlots | None = None,
        supports: np.ndarray | None = None,
    ) -> None:
        """Write frames' Jacobian (6, nv), drift (6,) and placement (4, 4) in world, as
        :meth:`frame_jacobian_in_world`, :meth:`frame_drift_in_world` and
        :meth:`frame_placement_in_world` give them (Pinocchio's), into ``jacobians``
        (n, 6, nv), ``drifts`` (n, 6) and ``placements`` (n, 4, 4): each frame of
        ``frame_ids`` at its index, or only those at the indices ``slots``.

        With ``supports`` (n, nv), each frame's :meth:`Robot.frame_support_mask`, the
        placements and Jacobians are written in one compiled pass from ``oMf`` and the joint
        Jacobians (:func:`frames_in_world`, the same values as ``homogeneous`` and
        ``getFrameJacobian``); a caller that fills the same frames every tick hands
        ``slots`` as a :class:`FrameSlots` made once."""
        model, data = self.model, self.data
        fill = slots
        if isinstance(slots, FrameSlots):
            slots = slots.indices
        if supports is None:
            for i in range(len(frame_ids)) if slots is None else slots:
                fid = frame_ids[i]
                jacobians[i] = pin.getFrameJacobian(model, data, fid, _LWA)
                drifts[i] = pin.getFrameClassicalAcceleration(model, data, fid, _LWA).vector
                placements[i] = self.frame_placement_in_world(fid).homogeneous
            return
        if not isinstance(fill, FrameSlots):
            fill = FrameSlots.of(frame_ids, range(len(frame_ids)) if slots is None else slots)
        for i in fill.indices:
            drifts[i] = pin.getFrameClassicalAcceleration(model, data, frame_ids[i], _LWA).vector
        rows = self._placement_rows
        if rows is None:  # oMf not laid out as one array: its placements copied one by one
            rows = self._copied_placement_rows(frame_ids, fill.indices)
        frames_in_world(self._J, rows, fill.frame_ids, supports, fill.slots, placements, jacobians)

    def _copied_placement_rows(self, frame_ids: list[int], indices: list[int]) -> np.ndarray:
        """:func:`placement_rows`' rows of these frames, copied from ``oMf`` (the others 0)."""
        rows = np.zeros((self.model.nframes, _SE3_DOUBLES))
        for i in indices:
            placement = self._oMf[frame_ids[i]]
            rows[frame_ids[i], :9] = placement.rotation.ravel(order="F")
            rows[frame_ids[i], 9:] = placement.translation
        return rows

    @property
    def joint_jacobians_in_world(self) -> np.ndarray:
        """Pinocchio's ``data.J`` (6, nv): every joint's motion subspace in the world frame."""
        return self._J

    @property
    def joint_jacobians_time_variation(self) -> np.ndarray:
        """Pinocchio's ``data.dJ`` (6, nv): the time variation of ``data.J`` along v."""
        return self._dJ

    @property
    def centroidal_momentum_matrix_derivative(self) -> np.ndarray:
        """Adot_g (6, nv): the time variation of A_g (``centroidal_drift = Adot_g v``)."""
        return self._dAg

    def frame_jacobian_in_world(self, frame_id: int) -> np.ndarray:
        """Frame Jacobian (6, nv), rows [linear velocity of the origin; angular velocity], world axes."""
        return self._frame(frame_id)[0]

    def frame_drift_in_world(self, frame_id: int) -> np.ndarray:
        """Jdot v of the frame (6,): classical acceleration of its origin at qdd = 0, world axes."""
        return self._frame(frame_id)[1]

    def frame_placement_in_world(self, frame_id: int) -> pin.SE3:
        """Placement of the frame in world (``oMf``, from :meth:`update`; no Jacobian is
        computed for it). A reference into the state's data: it follows the next update."""
        placement = self._placements.get(frame_id)
        if placement is None:
            placement = self._placements[frame_id] = self._oMf[frame_id]
        return placement

    def frame_rotation_to_world(self, frame_id: int) -> np.ndarray:
        """(3, 3) the frame's rotation to world (``oMf``'s, from :meth:`update`): Pinocchio's
        view of it, made on first use and kept, since it follows every update in place (the
        array is the state's: do not write to it)."""
        rotation = self._rotations.get(frame_id)
        if rotation is None:
            rotation = self._rotations[frame_id] = self.frame_placement_in_world(frame_id).rotation
        return rotation

    @property
    def frame_placement_rows(self) -> np.ndarray:
        """(n_frames, 12) every frame's placement in world (``oMf``, from :meth:`update`), a
        row per frame: its rotation, column-major, then its translation. A view that follows
        every update (:func:`placement_rows`), for compiled code to read placements from;
        where ``oMf`` is not laid out so, a copy of this update's."""
        rows = self._placement_rows
        if rows is None:
            every_frame = list(range(self.model.nframes))
            rows = self._copied_placement_rows(every_frame, every_frame)
        return rows

    def frame_velocity_in_world(self, frame_id: int) -> np.ndarray:
        """Velocity (6,) [linear of the origin; angular] in world axes, ``J v``."""
        vel = self._velocities.get(frame_id)
        if vel is None:
            vel = self.frame_jacobian_in_world(frame_id) @ self.v
            self._velocities[frame_id] = vel
        return vel

    @property
    def joint_positions_rad(self) -> np.ndarray:
        """Actuated joint angles (nu,)."""
        return self.q[JOINTS_Q]

    @property
    def joint_velocities_rad_s(self) -> np.ndarray:
        """Actuated joint rates (nu,)."""
        return self.v[JOINTS_V]
