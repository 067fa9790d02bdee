"""The paper's evaluation system (sec. V) as pure functions over time series.

Every function here takes plain numbers or numpy arrays (time in seconds, signals in
SI units) and returns numbers; none reads a log. :mod:`armswing.evaluation.summary`
applies them to a logged :class:`~armswing.experiment.run_log.Run`. A quantity that
cannot be computed from the given signals (no flight phase, never at rest) comes back
as ``math.nan``; the adapter says why.

Agility (sec. V-A): :func:`hdma_m_per_s` (eq. 37) and
:func:`vertical_jumping_agility_m_per_s` (Haldane et al. 2016, the indicator eq. 37
derives from). Stability (sec. V-B): :func:`settling_time_s`,
:func:`stabilization_time_s` and the total landing steady-state error,
:func:`tlse_sum` and :func:`tlse_integral`. Energy (sec. V-C):
:func:`joint_power_w`, :func:`absolute_joint_work_j`, :func:`limb_power_w`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from armswing.errors import ArmswingError


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def _check_time(time_s: np.ndarray, n: int, what: str) -> None:
    if time_s.ndim != 1 or len(time_s) != n:
        raise ArmswingError(
            f"{what}: time_s has shape {time_s.shape}; expected ({n},), one time per sample"
        )
    if n > 1 and not np.all(np.diff(time_s) > 0.0):
        raise ArmswingError(f"{what}: time_s must be strictly increasing")


# --------------------------------------------------------------------------- phases


@dataclass(frozen=True)
class PhaseTimes:
    """When each phase of a jump begins [s]; ``nan`` for a phase that never happens.

    Attributes:
        jumping_s: Onset of the push-off (the onset of actuation of the paper's t_stance).
        takeoff_s: Take-off: the first sample of the flight phase.
        touchdown_s: Touch-down: the first sample of the landing phase.
    """

    jumping_s: float
    takeoff_s: float
    touchdown_s: float

    @property
    def stance_duration_s(self) -> float:
        """t_stance of eq. (37): from the onset of actuation to take-off [s]."""
        return self.takeoff_s - self.jumping_s

    @property
    def flight_duration_s(self) -> float:
        """t_flight of eq. (37): from take-off to touch-down [s]."""
        return self.touchdown_s - self.takeoff_s


def phase_start_time_s(time_s: np.ndarray, phase: np.ndarray, name: str) -> float:
    """Time of the first sample whose phase is ``name`` [s], ``nan`` if there is none."""
    hits = np.flatnonzero(np.asarray(phase) == name)
    return float(time_s[hits[0]]) if hits.size else math.nan


def phase_times_s(time_s: np.ndarray, phase: np.ndarray) -> PhaseTimes:
    """The phase switch times of a jump from its per-sample phase labels."""
    return PhaseTimes(
        jumping_s=phase_start_time_s(time_s, phase, "jumping"),
        takeoff_s=phase_start_time_s(time_s, phase, "flight"),
        touchdown_s=phase_start_time_s(time_s, phase, "landing"),
    )


# --------------------------------------------------------------------------- agility


def hdma_m_per_s(
    height_m: float, distance_m: float, stance_duration_s: float, flight_duration_s: float
) -> float:
    """Highly dynamic motion agility, eq. (37).

    HDMA = sqrt(h^2 + d^2) / (t_stance + t_flight)

    Args:
        height_m: Motion height h [m].
        distance_m: Motion distance d [m].
        stance_duration_s: t_stance, from the onset of actuation to take-off [s].
        flight_duration_s: t_flight, from take-off to touch-down [s].

    Returns:
        HDMA [m/s]; ``nan`` if an input is not finite or a duration is not positive
        (a jump without a flight phase has no t_flight).
    """
    if not _finite(height_m, distance_m, stance_duration_s, flight_duration_s):
        return math.nan
    if stance_duration_s <= 0.0 or flight_duration_s <= 0.0:
        return math.nan
    return math.hypot(height_m, distance_m) / (stance_duration_s + flight_duration_s)


def vertical_jumping_agility_m_per_s(
    height_m: float, stance_duration_s: float, apogee_duration_s: float
) -> float:
    """Vertical jumping agility of Haldane et al. (2016), from which eq. (37) is derived.

    agility = h / (t_stance + t_apogee)

    Args:
        height_m: Jump height h [m].
        stance_duration_s: t_stance, from the onset of actuation to take-off [s].
        apogee_duration_s: t_apogee, from take-off to the apex of the CoM [s].

    Returns:
        The agility [m/s]; ``nan`` if an input is not finite, t_stance is not positive or
        t_apogee is negative.
    """
    if not _finite(height_m, stance_duration_s, apogee_duration_s):
        return math.nan
    if stance_duration_s <= 0.0 or apogee_duration_s < 0.0:
        return math.nan
    return height_m / (stance_duration_s + apogee_duration_s)


def apex_height_m(com_z_m: np.ndarray, standing_com_z_m: float) -> float:
    """Reached height: CoM apex above the standing CoM height [m]; ``nan`` if empty."""
    z = np.asarray(com_z_m, dtype=float)
    if z.size == 0:
        return math.nan
    return float(np.max(z) - standing_com_z_m)


# --------------------------------------------------------------------------- stability


def settling_time_s(
    time_s: np.ndarray,
    signal: np.ndarray,
    threshold: float,
    start_time_s: float,
    dwell_s: float,
    target: float = 0.0,
) -> float:
    """First time after ``start_time_s`` at which ``signal`` enters the band
    ``|signal - target| <= threshold`` and stays in it for at least ``dwell_s``.

    The entry time is interpolated linearly between the last sample outside the band
    and the first inside it; a signal already in the band at ``start_time_s`` settles
    at ``start_time_s``. The band must hold until at least ``entry + dwell_s`` within
    the log, so a run that ends too soon after its last excursion has not settled.

    Args:
        time_s: (n,) sample times [s], strictly increasing.
        signal: (n,) the signal, in its own unit.
        threshold: Half-width of the rest band, in the signal's unit (> 0).
        start_time_s: Time from which to look (touch-down) [s].
        dwell_s: How long the signal must stay in the band [s] (>= 0).
        target: The rest value of the signal.

    Returns:
        The absolute settling time [s], ``nan`` if the signal never settles in the log.
    """
    t = np.asarray(time_s, dtype=float)
    s = np.asarray(signal, dtype=float)
    _check_time(t, len(s), "settling_time_s")
    if not threshold > 0.0:
        raise ArmswingError(f"settling_time_s: threshold must be positive, got {threshold}")
    if not dwell_s >= 0.0:
        raise ArmswingError(f"settling_time_s: dwell_s must be >= 0, got {dwell_s}")
    if not math.isfinite(start_time_s):
        return math.nan
    first = int(np.searchsorted(t, start_time_s, side="left"))
    if first >= len(t):
        return math.nan
    excess = np.abs(s - target) - threshold  # <= 0 inside the band
    inside = excess <= 0.0
    n = len(t)
    i = first
    while i < n:
        if not inside[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and inside[j + 1]:
            j += 1
        if i == 0 or inside[i - 1]:  # in the band from the start on
            entry = float(start_time_s)
        else:  # interpolate the crossing between the last sample outside and this one
            a, b = float(excess[i - 1]), float(excess[i])
            entry = float(t[i - 1] + a / (a - b) * (t[i] - t[i - 1]))
        entry = max(entry, float(start_time_s))
        if float(t[j]) - entry >= dwell_s:
            return entry
        i = j + 1
    return math.nan


@dataclass(frozen=True)
class StabilizationTime:
    """The paper's stabilization time (sec. V-B, Table III) and its parts.

    Attributes:
        duration_s: Latest settling time of all signals, minus touch-down [s]; ``nan``
            if some signal never settles.
        per_signal_s: Signal name -> its settling time minus touch-down [s] (``nan`` if
            that signal never settles).
        rest_time_s: Absolute time of rest (touch-down + duration) [s].
    """

    duration_s: float
    per_signal_s: dict[str, float]
    rest_time_s: float


def stabilization_time_s(
    time_s: np.ndarray,
    signals: Mapping[str, np.ndarray],
    thresholds: Mapping[str, float],
    touchdown_s: float,
    dwell_s: float,
) -> StabilizationTime:
    """Stabilization time: the latest of the times at which each signal reaches rest.

    The paper (sec. V-B) defines it as "the maximum time of vx, vz, pitch moment
    reaching static"; each signal's time is :func:`settling_time_s` with its threshold,
    measured from touch-down.

    Args:
        time_s: (n,) sample times [s].
        signals: Name -> (n,) signal (e.g. ``vx``, ``vz``, ``pitch``), rest value 0.
        thresholds: Name -> half-width of its rest band, same keys as ``signals``.
        touchdown_s: Touch-down time [s].
        dwell_s: How long each signal must stay in its band [s].
    """
    per_signal: dict[str, float] = {}
    for name in sorted(signals):
        if name not in thresholds:
            raise ArmswingError(f"stabilization_time_s: no threshold for signal '{name}'")
        t_settle = settling_time_s(time_s, signals[name], thresholds[name], touchdown_s, dwell_s)
        per_signal[name] = t_settle - touchdown_s
    values = list(per_signal.values())
    duration = max(values) if values and all(math.isfinite(v) for v in values) else math.nan
    return StabilizationTime(
        duration_s=duration, per_signal_s=per_signal, rest_time_s=touchdown_s + duration
    )


def settling_past_s(rest_time_s: float, planned_end_s: float) -> float:
    """How long after the end of the planned landing phase the robot comes to rest [s].

    ``rest_time_s - planned_end_s``: negative when it is at rest before the plan ends;
    ``nan`` if it never comes to rest. Unlike the stabilization time measured from
    touch-down (Table III), it leaves out the planned landing duration both scenarios share.
    """
    if not _finite(rest_time_s, planned_end_s):
        return math.nan
    return rest_time_s - planned_end_s


def tlse_sum(signal: np.ndarray, steady_state: float = 0.0) -> float:
    """Total landing steady-state error as the paper's units suggest: a sum over samples.

    TLSE_sum = sum_i |s_i - s_ss|

    Table II gives it in the signal's unit (m/s for a velocity), hence a sum over the
    landing phase's samples: it grows with the sampling rate (1 kHz here), see
    :func:`tlse_integral` for the rate-independent form.

    Args:
        signal: (n,) the signal over the landing phase.
        steady_state: Its value at rest (0 for vx, vz and the pitch momentum).
    """
    s = np.asarray(signal, dtype=float)
    return float(np.sum(np.abs(s - steady_state)))


def tlse_integral(time_s: np.ndarray, signal: np.ndarray, steady_state: float = 0.0) -> float:
    """Total landing steady-state error as a time integral (independent of the rate).

    TLSE_int = integral |s(t) - s_ss| dt  (trapezoidal rule); unit: signal unit x s.
    """
    t = np.asarray(time_s, dtype=float)
    s = np.asarray(signal, dtype=float)
    _check_time(t, len(s), "tlse_integral")
    if len(t) < 2:
        return 0.0
    return float(np.trapezoid(np.abs(s - steady_state), t))


# --------------------------------------------------------------------------- energy


def joint_power_w(tau_nm: np.ndarray, qd_rad_s: np.ndarray) -> np.ndarray:
    """Mechanical power of each joint, P = tau * qd [W], same shape as the inputs."""
    tau = np.asarray(tau_nm, dtype=float)
    qd = np.asarray(qd_rad_s, dtype=float)
    if tau.shape != qd.shape:
        raise ArmswingError(
            f"joint_power_w: tau_nm has shape {tau.shape} and qd_rad_s {qd.shape}; they must match"
        )
    return tau * qd


def absolute_joint_work_j(
    time_s: np.ndarray,
    tau_nm: np.ndarray,
    qd_rad_s: np.ndarray,
    interval_mask: np.ndarray | None = None,
) -> np.ndarray:
    """Absolute mechanical work of each joint, W_j = integral |tau_j qd_j| dt [J].

    The paper's energy consumption (sec. V-C, Fig. 12) is "the sum of joint work"; we
    count positive and negative work alike (a motor spends energy to brake as well).
    Trapezoidal rule over the samples.

    Args:
        time_s: (n,) sample times [s].
        tau_nm: (n,) or (n, k) joint torques [N m].
        qd_rad_s: Same shape, joint speeds [rad/s].
        interval_mask: Optional (n,) booleans: only the intervals [t_i, t_{i+1}] whose
            first sample is selected count (to split the work by phase).

    Returns:
        () or (k,) work per joint [J].
    """
    power = np.abs(joint_power_w(tau_nm, qd_rad_s))
    return _integrate_power(time_s, power, interval_mask, "absolute_joint_work_j")


def positive_joint_work_j(
    time_s: np.ndarray,
    tau_nm: np.ndarray,
    qd_rad_s: np.ndarray,
    interval_mask: np.ndarray | None = None,
) -> np.ndarray:
    """Positive mechanical work of each joint, W+_j = integral max(tau_j qd_j, 0) dt [J].

    The work the motors put into the robot, without the braking work that
    :func:`absolute_joint_work_j` also counts. Trapezoidal rule on the clipped power, with
    ``interval_mask`` as there.

    Returns:
        () or (k,) work per joint [J].
    """
    power = np.maximum(joint_power_w(tau_nm, qd_rad_s), 0.0)
    return _integrate_power(time_s, power, interval_mask, "positive_joint_work_j")


def _integrate_power(
    time_s: np.ndarray, power_w: np.ndarray, interval_mask: np.ndarray | None, what: str
) -> np.ndarray:
    """Trapezoidal integral of (n,) or (n, k) power over the intervals selected by their
    first sample (all without a mask) [J]."""
    t = np.asarray(time_s, dtype=float)
    _check_time(t, power_w.shape[0], what)
    if len(t) < 2:
        return np.zeros(power_w.shape[1:])
    dt = np.diff(t)
    interval = 0.5 * (power_w[:-1] + power_w[1:])
    if power_w.ndim == 2:
        dt = dt[:, None]
    energy = interval * dt
    if interval_mask is not None:
        energy = energy[np.asarray(interval_mask, dtype=bool)[:-1]]
    return np.asarray(np.sum(energy, axis=0), dtype=float)


def time_at_joint_limits_s(
    time_s: np.ndarray,
    q_rad: np.ndarray,
    lower_rad: np.ndarray,
    upper_rad: np.ndarray,
    margin_rad: float,
    interval_mask: np.ndarray | None = None,
) -> float:
    """Time during which at least one joint is within ``margin_rad`` of a position limit [s].

    An interval ``[t_i, t_{i+1}]`` counts when its first sample has a joint with
    ``q <= lower + margin`` or ``q >= upper - margin``.

    Args:
        time_s: (n,) sample times [s].
        q_rad: (n, k) joint positions [rad].
        lower_rad, upper_rad: (k,) the joints' limits [rad].
        margin_rad: How close to a limit counts as at it [rad], >= 0.
        interval_mask: Optional (n,) booleans selecting intervals by their first sample.
    """
    t = np.asarray(time_s, dtype=float)
    q = np.asarray(q_rad, dtype=float)
    _check_time(t, q.shape[0], "time_at_joint_limits_s")
    if not margin_rad >= 0.0:
        raise ArmswingError(f"time_at_joint_limits_s: margin_rad must be >= 0, got {margin_rad}")
    if len(t) < 2:
        return 0.0
    at = np.any(
        (q <= np.asarray(lower_rad) + margin_rad) | (q >= np.asarray(upper_rad) - margin_rad),
        axis=1,
    )
    selected = at[:-1]
    if interval_mask is not None:
        selected = selected & np.asarray(interval_mask, dtype=bool)[:-1]
    return float(np.sum(np.diff(t)[selected]))


def limb_power_w(tau_nm: np.ndarray, qd_rad_s: np.ndarray, absolute: bool = True) -> np.ndarray:
    """Power of a group of joints over time, sum_j |tau_j qd_j| (or the net sum) [W].

    Args:
        tau_nm: (n, k) torques of the group's joints [N m].
        qd_rad_s: (n, k) their speeds [rad/s].
        absolute: Sum of absolute joint powers (whose integral is the group's energy in
            :func:`absolute_joint_work_j`) if true, else the net mechanical power.

    Returns:
        (n,) power [W].
    """
    power = joint_power_w(tau_nm, qd_rad_s)
    if power.ndim != 2:
        raise ArmswingError(f"limb_power_w: expected (n, k) arrays, got shape {power.shape}")
    return np.sum(np.abs(power) if absolute else power, axis=1)


# --------------------------------------------------------------------------- contact


def foot_slip_m(foot_xy_m: np.ndarray, in_contact: np.ndarray) -> float:
    """Largest horizontal drift of a foot within any of its contact intervals [m].

    For each run of consecutive samples in contact, the distance of the sole from where
    it was at the first sample of the run; the maximum over all runs. 0 without contact.

    Args:
        foot_xy_m: (n, 2) sole position x, y in world [m].
        in_contact: (n,) booleans.
    """
    xy = np.asarray(foot_xy_m, dtype=float)
    contact = np.asarray(in_contact, dtype=bool)
    if xy.ndim != 2 or xy.shape[1] != 2 or len(contact) != len(xy):
        raise ArmswingError(
            f"foot_slip_m: expected (n, 2) positions and (n,) contacts, got {xy.shape} and "
            f"{contact.shape}"
        )
    worst = 0.0
    start: int | None = None
    for i, c in enumerate(contact):
        if c and start is None:
            start = i
        if (not c or i == len(contact) - 1) and start is not None:
            stop = i + 1 if c else i
            drift = np.linalg.norm(xy[start:stop] - xy[start], axis=1)
            worst = max(worst, float(np.max(drift)))
            start = None
    return worst


def peak_abs(values: np.ndarray) -> float:
    """max |x| over all samples, ignoring ``nan``; ``nan`` if there is no finite sample."""
    x = np.abs(np.asarray(values, dtype=float))
    finite = x[np.isfinite(x)]
    return float(np.max(finite)) if finite.size else math.nan


def friction_ratio(grf_xyz_n: np.ndarray, min_normal_force_n: float) -> np.ndarray:
    """|F_xy| / F_z per sample where F_z > ``min_normal_force_n`` (else ``nan``), cf. eq. (11)."""
    f = np.asarray(grf_xyz_n, dtype=float)
    tangential = np.hypot(f[:, 0], f[:, 1])
    normal = f[:, 2]
    ratio = np.full(len(f), math.nan)
    ok = normal > min_normal_force_n
    ratio[ok] = tangential[ok] / normal[ok]
    return ratio


def relative_change(value_as: float, value_nas: float) -> float:
    """(AS - NAS) / |NAS|; ``nan`` if either is not finite or NAS is 0."""
    if not _finite(value_as, value_nas) or value_nas == 0.0:
        return math.nan
    return (value_as - value_nas) / abs(value_nas)
