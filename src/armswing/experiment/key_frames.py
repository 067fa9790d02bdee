"""The key instants of a logged jump (the panels of the paper's Fig. 3), from its phases.

The phase column of a jump log takes the values of :data:`PHASES` in time order
(``stand``, ``crouch``, ``jumping``, ``flight``, ``landing``). The key instants are:

- ``crouch``: the deepest crouch, i.e. the lowest CoM height before take-off (over the
  ``crouch`` and ``jumping`` samples);
- ``take-off``: the first ``flight`` sample;
- ``apex``: the ``flight`` sample of highest CoM;
- ``touch-down``: the first ``landing`` sample after take-off;
- ``rest``: the last sample of the log.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from armswing.errors import SimulationError
from armswing.experiment.phases import LOG_PHASES as PHASES

KEY_FRAMES = ("crouch", "take-off", "apex", "touch-down", "rest")


def _first_index(mask: np.ndarray, what: str) -> int:
    hits = np.flatnonzero(mask)
    if hits.size == 0:
        raise SimulationError(f"the log has no {what}: cannot find the jump's key frames")
    return int(hits[0])


def key_times_from_log(
    times_s: np.ndarray, phases: Sequence[str] | np.ndarray, com_z_m: np.ndarray
) -> dict[str, float]:
    """The times [s] of the five key frames of a jump (see the module doc).

    Args:
        times_s: (n,) sample times [s], non-decreasing.
        phases: (n,) phase of each sample, one of :data:`PHASES`.
        com_z_m: (n,) CoM height in the world [m].

    Returns:
        ``{"crouch": t, "take-off": t, "apex": t, "touch-down": t, "rest": t}`` [s], in
        that (time) order.

    Raises:
        SimulationError: Arrays of different lengths, an unknown phase, or a log
            without a crouch/jumping sample, a flight or a landing after the flight.
    """
    times_s = np.asarray(times_s, dtype=float)
    com_z_m = np.asarray(com_z_m, dtype=float)
    phase = np.asarray(phases, dtype=str)
    n = times_s.shape[0]
    if times_s.ndim != 1 or phase.shape != (n,) or com_z_m.shape != (n,):
        raise SimulationError(
            f"times_s, phases and com_z_m have shapes {times_s.shape}, {phase.shape}, "
            f"{com_z_m.shape}: expected three 1-D arrays of one length"
        )
    unknown = sorted(set(phase.tolist()) - set(PHASES))
    if unknown:
        raise SimulationError(
            f"unknown phase(s) {', '.join(map(repr, unknown))} in the log: expected "
            f"{', '.join(PHASES)}"
        )
    i_takeoff = _first_index(phase == "flight", "'flight' phase")
    before = np.arange(n) < i_takeoff
    crouching = before & ((phase == "crouch") | (phase == "jumping"))
    _first_index(crouching, "'crouch' or 'jumping' sample before take-off")
    i_crouch = int(np.flatnonzero(crouching)[np.argmin(com_z_m[crouching])])
    i_touchdown = _first_index((phase == "landing") & ~before, "'landing' phase after 'flight'")
    in_flight = (phase == "flight") & (np.arange(n) < i_touchdown)
    i_apex = int(np.flatnonzero(in_flight)[np.argmax(com_z_m[in_flight])])
    indices = (i_crouch, i_takeoff, i_apex, i_touchdown, n - 1)
    return {name: float(times_s[i]) for name, i in zip(KEY_FRAMES, indices, strict=True)}
