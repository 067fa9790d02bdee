"""The compiled steps of the MuJoCo backend's tick: the command into ``d.ctrl`` and the
observation out of ``d.qpos``, ``d.qvel`` and ``d.contact``, each one pass over MuJoCo's
arrays with index maps gathered once (:class:`~armswing.sim.mujoco_backend.MujocoBackend`).

Each kernel does the arithmetic of the Python it replaced in the same order, so that the
same state gives the same bits:

- the base rotation from the quaternion as Eigen's ``Quaternion.normalized()`` and
  ``toRotationMatrix()`` compute it (Pinocchio's ``pin.Quaternion``: the squared norm
  summed as ``(x^2 + z^2) + (y^2 + w^2)``, each coefficient divided by the norm), and
  ``R^T v`` as three dot products in index order;
- a contact's force in its frame as MuJoCo's ``mj_contactForce`` decodes it (pyramidal
  cone: normal = sum of the pyramid's forces, tangent ``i`` = ``(f_2i - f_2i+1) mu_i``;
  elliptic: the forces copied), then ``frame^T f`` as three dot products in index order.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from armswing.robot.actuator import torque_bounds_at


@numba.njit(cache=True, nogil=True)
def pin_state_from_qpos(
    qpos: np.ndarray,
    qvel: np.ndarray,
    q_from_qpos: np.ndarray,
    v_from_qvel: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
) -> None:
    """Pinocchio ``(q, v)`` of MuJoCo's ``(qpos, qvel)`` into ``q`` (nq,) and ``v`` (nv,):
    ``q = qpos[q_from_qpos]``, ``v = qvel[v_from_qvel]`` with the base linear velocity
    rotated from world into the base frame, ``v_lin = R^T v_lin_world``, ``R`` the
    normalised base quaternion's rotation (q[3:7] = x, y, z, w). The caller allocates them
    (cheaper than two arrays returned to Python)."""
    for i in range(q.shape[0]):
        q[i] = qpos[q_from_qpos[i]]
    for i in range(v.shape[0]):
        v[i] = qvel[v_from_qvel[i]]
    x, y, z, w = q[3], q[4], q[5], q[6]
    norm = math.sqrt((x * x + z * z) + (y * y + w * w))
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    tx, ty, tz = 2.0 * x, 2.0 * y, 2.0 * z
    twx, twy, twz = tx * w, ty * w, tz * w
    txx, txy, txz = tx * x, ty * x, tz * x
    tyy, tyz, tzz = ty * y, tz * y, tz * z
    r00, r01, r02 = 1.0 - (tyy + tzz), txy - twz, txz + twy
    r10, r11, r12 = txy + twz, 1.0 - (txx + tzz), tyz - twx
    r20, r21, r22 = txz - twy, tyz + twx, 1.0 - (txx + tyy)
    a, b, c = v[0], v[1], v[2]
    v[0] = r00 * a + r10 * b + r20 * c
    v[1] = r01 * a + r11 * b + r21 * c
    v[2] = r02 * a + r12 * b + r22 * c


@numba.njit(cache=True, nogil=True)
def sole_contacts_and_wrenches(
    geom1: np.ndarray,
    geom2: np.ndarray,
    frame: np.ndarray,
    contact_pos_in_world_m: np.ndarray,
    efc_address: np.ndarray,
    dim: np.ndarray,
    friction: np.ndarray,
    efc_force: np.ndarray,
    pyramidal: bool,
    body_pos_in_world_m: np.ndarray,
    body_rotation_to_world: np.ndarray,
    foot_bodies: np.ndarray,
    sole_in_body_m: np.ndarray,
    foot_of_geom: np.ndarray,
    corner_of_geom: np.ndarray,
    contacts: np.ndarray,
    wrenches: np.ndarray,
    foot_contacts: np.ndarray,
) -> None:
    """Mark each sole-corner contact in ``contacts`` (2, n_corners) and ``foot_contacts`` (2,),
    and add its wrench on the foot to ``wrenches`` (2, 6) [force; torque about the sole
    origin], in contact order.

    Each contact's force on geom2 in world axes is ``frame^T f`` with ``f`` the first three
    of ``mj_contactForce`` (see the module docstring). A corner that is geom1 takes minus
    that force (checked first), one that is geom2 the force itself; contacts of no sole
    corner are skipped. The torque is ``r x f``, each component one product minus another,
    with ``r`` from the sole origin, ``xpos + xmat s`` of the foot's body (``s`` its
    ``sole_in_body_m`` row, dot products in index order).
    """
    origins = np.empty((2, 3))
    for foot in range(2):
        b = foot_bodies[foot]
        s = sole_in_body_m[foot]
        for r in range(3):
            rot = body_rotation_to_world[b, 3 * r : 3 * r + 3]
            origins[foot, r] = body_pos_in_world_m[b, r] + (
                rot[0] * s[0] + rot[1] * s[1] + rot[2] * s[2]
            )
    for k in range(geom1.shape[0]):
        foot = foot_of_geom[geom1[k]]
        if foot >= 0:
            corner = corner_of_geom[geom1[k]]
            sign = -1.0
        else:
            foot = foot_of_geom[geom2[k]]
            corner = corner_of_geom[geom2[k]]
            sign = 1.0
            if foot < 0:
                continue
        f0 = f1 = f2 = 0.0
        adr, n = efc_address[k], dim[k]
        if adr >= 0:
            if not pyramidal:
                f0 = efc_force[adr]
                if n > 1:
                    f1, f2 = efc_force[adr + 1], efc_force[adr + 2]
            elif n == 1:
                f0 = efc_force[adr]
            else:
                for i in range(2 * (n - 1)):
                    f0 += efc_force[adr + i]
                f1 = (efc_force[adr] - efc_force[adr + 1]) * friction[k, 0]
                f2 = (efc_force[adr + 2] - efc_force[adr + 3]) * friction[k, 1]
        fr = frame[k]
        contacts[foot, corner] = True
        foot_contacts[foot] = True
        fx = sign * (fr[0] * f0 + fr[3] * f1 + fr[6] * f2)
        fy = sign * (fr[1] * f0 + fr[4] * f1 + fr[7] * f2)
        fz = sign * (fr[2] * f0 + fr[5] * f1 + fr[8] * f2)
        rx = contact_pos_in_world_m[k, 0] - origins[foot, 0]
        ry = contact_pos_in_world_m[k, 1] - origins[foot, 1]
        rz = contact_pos_in_world_m[k, 2] - origins[foot, 2]
        wrenches[foot, 0] += fx
        wrenches[foot, 1] += fy
        wrenches[foot, 2] += fz
        wrenches[foot, 3] += ry * fz - rz * fy
        wrenches[foot, 4] += rz * fx - rx * fz
        wrenches[foot, 5] += rx * fy - ry * fx


@numba.njit(cache=True, nogil=True)
def command_to_ctrl(
    torque_nm: np.ndarray,
    qvel: np.ndarray,
    joint_dof_adr: np.ndarray,
    actuator_ids: np.ndarray,
    peak: np.ndarray,
    no_load: np.ndarray,
    slope_span: np.ndarray,
    braking_full_torque: bool,
    applied_nm: np.ndarray,
    ctrl: np.ndarray,
) -> bool:
    """The actuator model (:meth:`~armswing.robot.actuator.ActuatorModel.apply`) at the
    joint speeds ``qvel[joint_dof_adr]`` into ``applied_nm`` (nu,) and ``ctrl[actuator_ids]``;
    False (and nothing written) when the command is not all finite."""
    for i in range(torque_nm.shape[0]):
        if not math.isfinite(torque_nm[i]):
            return False
    for i in range(peak.shape[0]):
        lower, upper = torque_bounds_at(
            qvel[joint_dof_adr[i]], peak[i], no_load[i], slope_span[i], braking_full_torque
        )
        applied_nm[i] = min(max(torque_nm[i], lower), upper)
        ctrl[actuator_ids[i]] = applied_nm[i]
    return True


@numba.njit(cache=True, nogil=True)
def state_finite(qpos: np.ndarray, qvel: np.ndarray) -> bool:
    """Whether every entry of ``qpos`` and ``qvel`` is finite."""
    return bool(np.isfinite(qpos).all() and np.isfinite(qvel).all())
