"""Perturbations of a run: what the simulated world does that the controller does not model.

All are off by default, and the controller keeps the nominal model (the robot config's
masses, friction and timing) unless a field says otherwise:

- :class:`ModelMismatch`: the simulated bodies' masses and inertias scaled (all bodies, or
  by body name), and the simulated friction apart from the controller's;
- actuation delay: the torques computed at tick k are applied at tick k + N;
- :class:`MeasurementNoise`: Gaussian noise on what the controller reads (joint positions
  and velocities, base orientation and angular velocity), from a seed; the log keeps the
  true state;
- :class:`PushEvent`: an impulse on the torso, at an event of the jump (``"takeoff"``,
  ``"apex"``, ``"touchdown"``) or at a time, after an offset.

:class:`Perturbations` groups them; it is the ``perturbation`` field of
:class:`~armswing.experiment.config.JumpConfig` and the ``[perturbation]`` table of a jump
config file (``[perturbation.push]`` and ``[perturbation.noise]`` as sub-tables).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from typing import Any

import numpy as np
import pinocchio as pin

from armswing.errors import ConfigError
from armswing.robot.info import BASE_ANGULAR_V, BASE_QUATERNION_Q, JOINTS_Q, JOINTS_V

PUSH_EVENTS = ("takeoff", "apex", "touchdown")
"""The jump events a push may be triggered by (or a time in seconds)."""


def _finite(owner: str, name: str, value: Any, lowest: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ConfigError(f"{owner}.{name} must be a finite number, got {value!r}")
    if lowest is not None and value < lowest:
        raise ConfigError(f"{owner}.{name} must be >= {lowest:g}, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class PushEvent:
    """An impulse on the torso body, triggered by an event of the jump.

    Attributes:
        at: ``"none"`` (no push), a jump event of :data:`PUSH_EVENTS`, or a time [s] from
            the start of the run.
        offset_s: Delay from the event to the start of the push [s], >= 0.
        impulse_n_s: Impulse [N s] = force x duration, >= 0.
        duration_s: Duration [s] over which the constant force acts, > 0.
        direction: (x, y, z) direction in the world (normalised); (-1, 0, 0) pushes backwards.
    """

    at: str | float = "none"
    offset_s: float = 0.0
    impulse_n_s: float = 0.0
    duration_s: float = 0.02
    direction: tuple[float, float, float] = (-1.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        owner = "perturbation.push"
        if isinstance(self.at, str):
            if self.at not in ("none", *PUSH_EVENTS):
                raise ConfigError(
                    f"{owner}.at must be 'none', one of {list(PUSH_EVENTS)} or a time in "
                    f"seconds, got {self.at!r}"
                )
        else:
            _finite(owner, "at", self.at, 0.0)
        _finite(owner, "offset_s", self.offset_s, 0.0)
        _finite(owner, "impulse_n_s", self.impulse_n_s, 0.0)
        if _finite(owner, "duration_s", self.duration_s) <= 0.0:
            raise ConfigError(f"{owner}.duration_s must be > 0, got {self.duration_s!r}")
        d = self.direction
        if not (isinstance(d, tuple | list) and len(d) == 3):
            raise ConfigError(f"{owner}.direction must be 3 numbers (x, y, z), got {d!r}")
        for i, c in enumerate(d):
            _finite(owner, f"direction[{i}]", c)
        if float(np.linalg.norm(np.asarray(d, dtype=float))) == 0.0:
            raise ConfigError(f"{owner}.direction must not be zero, got {d!r}")
        object.__setattr__(self, "direction", tuple(float(c) for c in d))

    @property
    def enabled(self) -> bool:
        return self.at != "none" and self.impulse_n_s > 0.0

    def force_in_world_n(self) -> np.ndarray:
        """The constant force [N] over the push: impulse / duration along the direction."""
        unit = np.asarray(self.direction, dtype=float)
        unit = unit / np.linalg.norm(unit)
        return self.impulse_n_s / self.duration_s * unit


@dataclass(frozen=True)
class MeasurementNoise:
    """Zero-mean Gaussian noise on what the controller reads, standard deviations.

    Attributes:
        joint_position_rad: On each joint angle [rad].
        joint_velocity_rad_s: On each joint velocity [rad/s].
        base_orientation_rad: On the base orientation, a rotation vector applied on the
            right of the true orientation [rad].
        base_angular_velocity_rad_s: On the base angular velocity (base frame) [rad/s].
        seed: Seed of the noise's random generator (same seed, same noise).
    """

    joint_position_rad: float = 0.0
    joint_velocity_rad_s: float = 0.0
    base_orientation_rad: float = 0.0
    base_angular_velocity_rad_s: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name == "seed":
                if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
                    raise ConfigError(
                        f"perturbation.noise.seed must be an integer >= 0, got {self.seed!r}"
                    )
            else:
                _finite("perturbation.noise", f.name, getattr(self, f.name), 0.0)

    @property
    def enabled(self) -> bool:
        return any(getattr(self, f.name) > 0.0 for f in fields(self) if f.name != "seed")


class NoiseSource:
    """Draws :class:`MeasurementNoise` samples, one per tick, from its seed."""

    def __init__(self, noise: MeasurementNoise, nu: int) -> None:
        self.noise = noise
        self.nu = nu
        self.rng = np.random.default_rng(noise.seed)

    def corrupt(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A noisy copy of ``(q, v)`` (Pinocchio convention); the inputs are unchanged."""
        n, rng, nu = self.noise, self.rng, self.nu
        # Always draw every component, so that one component's value does not change the
        # others' samples.
        dq_joint = rng.standard_normal(nu) * n.joint_position_rad
        dv_joint = rng.standard_normal(nu) * n.joint_velocity_rad_s
        d_rot = rng.standard_normal(3) * n.base_orientation_rad
        d_omega = rng.standard_normal(3) * n.base_angular_velocity_rad_s
        q_out, v_out = np.array(q, dtype=float), np.array(v, dtype=float)
        q_out[JOINTS_Q] += dq_joint
        v_out[JOINTS_V] += dv_joint
        v_out[BASE_ANGULAR_V] += d_omega
        if n.base_orientation_rad > 0.0:
            x, y, z, w = q_out[BASE_QUATERNION_Q]
            quat = pin.Quaternion(w, x, y, z)
            rotated = pin.Quaternion(quat.toRotationMatrix() @ pin.exp3(d_rot))
            rotated.normalize()
            q_out[BASE_QUATERNION_Q] = [rotated.x, rotated.y, rotated.z, rotated.w]
        return q_out, v_out


@dataclass(frozen=True)
class ModelMismatch:
    """The simulated robot's bodies differ from the controller's model.

    Attributes:
        mass_scale: Every simulated body's mass and inertia times this (> 0).
        inertia_scale: Every simulated body's rotational inertia times this, on top (> 0).
        body_mass_scale: Per MuJoCo body name, its mass and inertia times this (> 0), on top
            of ``mass_scale``.
        friction: The simulated friction coefficient of the floor and the soles; None keeps
            the robot config's (which the controller always uses).
    """

    mass_scale: float = 1.0
    inertia_scale: float = 1.0
    body_mass_scale: dict[str, float] = field(default_factory=dict)
    friction: float | None = None

    def __post_init__(self) -> None:
        owner = "perturbation"
        for name in ("mass_scale", "inertia_scale"):
            if _finite(owner, name, getattr(self, name)) <= 0.0:
                raise ConfigError(f"{owner}.{name} must be > 0, got {getattr(self, name)!r}")
        if not isinstance(self.body_mass_scale, dict):
            raise ConfigError(
                f"{owner}.body_mass_scale must be a table of body name = scale, got "
                f"{self.body_mass_scale!r}"
            )
        for body, scale in self.body_mass_scale.items():
            if _finite(owner, f"body_mass_scale.{body}", scale) <= 0.0:
                raise ConfigError(f"{owner}.body_mass_scale.{body} must be > 0, got {scale!r}")
        if self.friction is not None and _finite(owner, "friction", self.friction) <= 0.0:
            raise ConfigError(f"{owner}.friction must be > 0, got {self.friction!r}")

    @property
    def enabled(self) -> bool:
        return (
            self.mass_scale != 1.0
            or self.inertia_scale != 1.0
            or any(s != 1.0 for s in self.body_mass_scale.values())
            or self.friction is not None
        )


@dataclass(frozen=True)
class Perturbations:
    """Everything a run's simulated world does beyond the nominal model (all off by default).

    Attributes:
        model: Simulated mass, inertia and friction apart from the controller's.
        delay_ticks: Actuation delay in control ticks (the torque of tick k acts at k + N).
        delay_s: The same delay in seconds (a whole number of control periods); at most one
            of ``delay_ticks`` and ``delay_s`` is non-zero.
        noise: Measurement noise on the controller's inputs.
        push: An impulse on the torso at an event of the jump.
    """

    model: ModelMismatch = field(default_factory=ModelMismatch)
    delay_ticks: int = 0
    delay_s: float = 0.0
    noise: MeasurementNoise = field(default_factory=MeasurementNoise)
    push: PushEvent = field(default_factory=PushEvent)

    def __post_init__(self) -> None:
        if (
            isinstance(self.delay_ticks, bool)
            or not isinstance(self.delay_ticks, int)
            or self.delay_ticks < 0
        ):
            raise ConfigError(
                f"perturbation.delay_ticks must be an integer >= 0, got {self.delay_ticks!r}"
            )
        _finite("perturbation", "delay_s", self.delay_s, 0.0)
        if self.delay_ticks and self.delay_s:
            raise ConfigError(
                "perturbation: set one of delay_ticks and delay_s, not both "
                f"(got {self.delay_ticks} ticks and {self.delay_s} s)"
            )

    def delay_in_ticks(self, control_dt_s: float) -> int:
        """The actuation delay in control ticks; a ``delay_s`` must be whole ticks."""
        if not self.delay_s:
            return self.delay_ticks
        ticks = self.delay_s / control_dt_s
        if abs(ticks - round(ticks)) > 1e-9:
            raise ConfigError(
                f"perturbation.delay_s = {self.delay_s} s is not a whole number of control "
                f"periods of {control_dt_s} s; use e.g. {round(ticks) * control_dt_s:g} s"
            )
        return round(ticks)

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out["push"]["direction"] = list(self.push.direction)
        return out

    @classmethod
    def from_table(cls, table: Any, source: str = "<config>") -> Perturbations:
        """From a ``[perturbation]`` table (or run.json's record), refusing unknown keys."""
        if isinstance(table, Perturbations):
            return table
        if not isinstance(table, dict):
            raise ConfigError(f"{source}: 'perturbation' must be a table, got {table!r}")
        model_keys = {f.name for f in fields(ModelMismatch)}
        top_keys = {"delay_ticks", "delay_s", "noise", "push", "model"}
        known = sorted(model_keys | top_keys - {"model"})
        kwargs: dict[str, Any] = {}
        model: dict[str, Any] = dict(table.get("model", {}))
        for key, value in table.items():
            if key == "model":
                continue
            if key in model_keys:
                model[key] = value
            elif key in ("noise", "push"):
                sub_cls = MeasurementNoise if key == "noise" else PushEvent
                if not isinstance(value, dict):
                    raise ConfigError(f"{source}: 'perturbation.{key}' must be a table")
                sub_known = {f.name for f in fields(sub_cls)}
                for sub_key in value:
                    if sub_key not in sub_known:
                        raise ConfigError(
                            f"{source}: unknown key 'perturbation.{key}.{sub_key}'; known keys "
                            f"are {sorted(sub_known)}"
                        )
                sub = dict(value)
                if key == "push" and "direction" in sub and isinstance(sub["direction"], list):
                    sub["direction"] = tuple(sub["direction"])
                kwargs[key] = _build(sub_cls, sub, source)
            elif key in top_keys:
                kwargs[key] = value
            else:
                raise ConfigError(
                    f"{source}: unknown key 'perturbation.{key}'; known keys are {known}"
                )
        kwargs["model"] = _build(ModelMismatch, model, source)
        return _build(cls, kwargs, source)

    @property
    def enabled(self) -> bool:
        return (
            self.model.enabled
            or bool(self.delay_ticks or self.delay_s)
            or self.noise.enabled
            or self.push.enabled
        )


def _build(cls: Any, kwargs: dict[str, Any], source: str) -> Any:
    try:
        return cls(**kwargs)
    except ConfigError as e:
        raise ConfigError(f"{source}: {e}") from None
    except TypeError as e:  # a key the dataclass does not have
        raise ConfigError(f"{source}: {e}") from None


class DelayLine:
    """A first-in first-out line of N torque commands: what leaves it is what is applied."""

    def __init__(self, ticks: int) -> None:
        self.ticks = ticks
        self._queue: list[np.ndarray] = []

    def push(self, command: np.ndarray) -> np.ndarray:
        """Enter this tick's command; returns the one to apply now (the command of N ticks
        ago; the first command for the first N ticks)."""
        if self.ticks == 0:
            return command
        if not self._queue:
            self._queue = [command.copy() for _ in range(self.ticks)]
        self._queue.append(command.copy())
        return self._queue.pop(0)


__all__ = [
    "PUSH_EVENTS",
    "DelayLine",
    "MeasurementNoise",
    "ModelMismatch",
    "NoiseSource",
    "Perturbations",
    "PushEvent",
]
