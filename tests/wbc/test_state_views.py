"""A robot state's arrays are views into its Pinocchio data that keep that data alive.

Pinocchio's own arrays of a ``Data`` (``data.M``, ``data.Ag``) have no base: one kept after
its state is gone would read freed memory. The state's views hold the data, and follow
every update in place.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from random_states import random_state, rng_for

from armswing.robot.robot import Robot
from armswing.wbc import RobotState
from armswing.wbc.state import placement_rows


def _holds(array: np.ndarray, data: pin.Data) -> bool:
    """Whether ``data`` is reachable from ``array``'s chain of bases."""
    base = array.base
    while base is not None:
        if getattr(base, "data", None) is data:
            return True
        base = getattr(base, "base", None)
    return False


def test_the_states_arrays_keep_their_data_alive_and_follow_each_update(purple: Robot) -> None:
    model = purple.model
    state = RobotState(purple, purple.posture("standing"), np.zeros(purple.nv))
    arrays = {
        "mass_matrix": state.mass_matrix,
        "nonlinear_effects": state.nonlinear_effects,
        "centroidal_momentum_matrix": state.centroidal_momentum_matrix,
        "centroidal_momentum_matrix_derivative": state.centroidal_momentum_matrix_derivative,
    }
    for name, array in arrays.items():
        assert _holds(array, state.data), name
    q, v = purple.posture("crouch"), np.linspace(-0.5, 0.5, purple.nv)
    state.update(q, v)
    data = model.createData()
    pin.computeAllTerms(model, data, q, v)
    np.testing.assert_array_equal(state.mass_matrix, data.M)
    np.testing.assert_array_equal(state.nonlinear_effects, data.nle)
    np.testing.assert_array_equal(state.centroidal_momentum_matrix, data.Ag)
    assert arrays["mass_matrix"] is state.mass_matrix  # updated in place


def test_the_compiled_frame_jacobians_are_pinocchios_bit_for_bit(
    purple: Robot, minibiped: Robot
) -> None:
    """RobotState.fill_frames with the frames' support masks (the task table's way) writes
    the Jacobians getFrameJacobian gives, to the bit, at random states of two robots, for
    every frame of the model; drifts and placements are Pinocchio's in both ways."""
    for robot in (purple, minibiped):
        rng = rng_for(f"frame jacobians {robot.model.name}")
        frame_ids = list(range(1, robot.model.nframes))
        supports = np.array([robot.frame_support_mask(f) for f in frame_ids])
        n = len(frame_ids)
        for _ in range(20):
            state = random_state(robot, rng, tilt=0.5)
            compiled = [np.full((n, 6, robot.nv), np.nan), np.zeros((n, 6)), np.zeros((n, 4, 4))]
            reference = [np.zeros((n, 6, robot.nv)), np.zeros((n, 6)), np.zeros((n, 4, 4))]
            state.fill_frames(frame_ids, *compiled, supports=supports)
            state.fill_frames(frame_ids, *reference)
            for got, want in zip(compiled, reference, strict=True):
                np.testing.assert_array_equal(got, want)


def test_the_placements_view_follows_omf_and_its_fallback_fills_the_same(purple: Robot) -> None:
    """``placement_rows`` views ``oMf`` in place (each row a frame's rotation, column-major,
    then its translation, following every update); a state without the view (``oMf`` laid
    out otherwise) copies the placements one by one, to the same bits."""
    state = random_state(purple, rng_for("placement rows"), tilt=0.5)
    rows = placement_rows(state.data)
    assert rows is not None and _holds(rows, state.data)
    for fid in range(purple.model.nframes):
        placement = state.data.oMf[fid]
        np.testing.assert_array_equal(rows[fid, :9].reshape(3, 3).T, placement.rotation)
        np.testing.assert_array_equal(rows[fid, 9:], placement.translation)
    frame_ids = list(range(1, purple.model.nframes))
    supports = np.array([purple.frame_support_mask(f) for f in frame_ids])
    n = len(frame_ids)
    viewed = [np.zeros((n, 6, purple.nv)), np.zeros((n, 6)), np.zeros((n, 4, 4))]
    copied = [np.zeros((n, 6, purple.nv)), np.zeros((n, 6)), np.zeros((n, 4, 4))]
    state.fill_frames(frame_ids, *viewed, supports=supports)
    state._placement_rows = None
    state.fill_frames(frame_ids, *copied, supports=supports)
    for got, want in zip(copied, viewed, strict=True):
        np.testing.assert_array_equal(got, want)


def test_the_centroidal_rates_are_matmuls_bits(purple: Robot, minibiped: Robot) -> None:
    """``h_g`` and ``Adot_g v`` (one BLAS product each, not through matmul) are ``A @ v``
    to the bit, at random states of two robots."""
    for robot in (purple, minibiped):
        rng = rng_for(f"centroidal rates {robot.model.name}")
        for _ in range(50):
            state = random_state(robot, rng, tilt=0.5)
            momentum = state.centroidal_momentum_matrix @ state.v
            drift = state.centroidal_momentum_matrix_derivative @ state.v
            assert state.centroidal_momentum.tobytes() == momentum.tobytes()
            assert state.centroidal_drift.tobytes() == drift.tobytes()
