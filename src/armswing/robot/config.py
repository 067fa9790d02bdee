"""The robot config: the one file that names a biped's model, frames and postures.

A robot config is a small TOML file beside a URDF or MJCF model. It is the only
place where joint and frame names of a particular robot appear; everything in
armswing reads them from a :class:`RobotConfig`. See
``src/armswing/robots/purple/purple.toml`` for a complete example.
"""

from __future__ import annotations

import argparse
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from armswing.errors import ConfigError

ROBOTS_DIR = Path(__file__).resolve().parent.parent / "robots"
DEFAULT_ROBOT = ROBOTS_DIR / "purple" / "purple.toml"
MODEL_SUFFIXES = (".urdf", ".xml", ".mjcf")


@dataclass(frozen=True)
class RobotConfig:
    """Everything armswing needs to know about a biped beyond its model file.

    Attributes:
        name: Robot name.
        source_path: The TOML file this config was read from.
        model_path: URDF (``.urdf``) or MJCF (``.xml``/``.mjcf``) model file: the config's
            ``model = "file"``, or ``file`` of its ``[model]`` table.
        torso_frame: Frame of the torso (the trunk whose attitude is controlled).
        foot_frames: (left, right) sole frames: origin at the sole centre, z up.
        corners_in_foot_m: (4, 3) sole corners in the foot frame [m].
        friction: Coulomb friction coefficient mu of the feet on the ground.
        arm_joints: All joints of the arms.
        swing_joints: Arm joints whose common rotation is the F-SLIP flywheel.
        armature_kg_m2: Reflected rotor inertia per joint name [kg m^2].
        armature_default_kg_m2: Armature of joints not named in ``armature_kg_m2``.
        torque_limit_nm: Peak torque per joint [N m], overriding the model file's limits.
        speed_limit_rad_s: No-load speed per joint [rad/s], overriding the model file's.
        torque_speed_knee: Fraction of no-load speed up to which peak torque is available.
        postures: Named postures: joint name -> angle [rad]; unnamed joints are 0.
        package_dirs: Directories holding the packages of the model's ``package://NAME/...``
            mesh files (``[model] package_dirs``, relative to the config file); searched
            before ``ROS_PACKAGE_PATH`` (:mod:`armswing.robot.packages`).
    """

    name: str
    source_path: Path
    model_path: Path
    torso_frame: str
    foot_frames: tuple[str, str]
    corners_in_foot_m: np.ndarray
    friction: float
    arm_joints: tuple[str, ...]
    swing_joints: tuple[str, ...]
    armature_kg_m2: dict[str, float]
    armature_default_kg_m2: float
    torque_limit_nm: dict[str, float]
    speed_limit_rad_s: dict[str, float]
    torque_speed_knee: float
    postures: dict[str, dict[str, float]]
    package_dirs: tuple[Path, ...] = ()


_MISSING = object()
"""What :meth:`_Fields.get` returns for a missing field it has already reported."""


class _Fields:
    """Typed access to a TOML table that reports a bad field as a :class:`ConfigError`
    naming it, collected in ``errors`` (shared by the sub-tables), and gives a stand-in
    value instead, so that one pass finds every bad field. A table that is missing or not
    a table is one error; its fields then give stand-ins without more errors."""

    def __init__(
        self,
        path: Path,
        table: dict[str, Any],
        prefix: str = "",
        errors: list[ConfigError] | None = None,
        absent: bool = False,
    ) -> None:
        self.path = path
        self.table = table
        self.prefix = prefix
        self.errors: list[ConfigError] = [] if errors is None else errors
        self.absent = absent

    def _where(self, key: str) -> str:
        return f"{self.path}: field '{self.prefix}{key}'"

    def fail(self, message: str) -> None:
        """Report one bad field (``message`` names it, see :meth:`_where`)."""
        if not self.absent:
            self.errors.append(ConfigError(message))

    def get(self, key: str, default: Any = None) -> Any:
        if key not in self.table:
            if default is None:
                self.fail(f"{self._where(key)} is missing")
                return _MISSING
            return default
        return self.table[key]

    def sub(self, key: str, required: bool = True) -> _Fields:
        value = self.table.get(key, None if required else {})
        if value is None:
            self.fail(f"{self._where(key)} is missing: expected a table [{self.prefix}{key}]")
        elif not isinstance(value, dict):
            self.fail(f"{self._where(key)} must be a table, got {type(value).__name__}")
        if isinstance(value, dict):
            return _Fields(self.path, value, f"{self.prefix}{key}.", self.errors, self.absent)
        return _Fields(self.path, {}, f"{self.prefix}{key}.", self.errors, absent=True)

    def string(self, key: str) -> str:
        value = self.get(key)
        if value is _MISSING:
            return ""
        if not isinstance(value, str) or not value:
            self.fail(f"{self._where(key)} must be a non-empty string, got {value!r}")
            return ""
        return value

    def number(
        self,
        key: str,
        default: float | None = None,
        lo: float | None = None,
        hi: float | None = None,
    ) -> float:
        value = self.get(key, default)
        stand_in = default if default is not None else (lo if lo is not None else 0.0)
        if value is _MISSING:
            return stand_in
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.fail(f"{self._where(key)} must be a number, got {value!r}")
            return stand_in
        value = float(value)
        if (
            not np.isfinite(value)
            or (lo is not None and value < lo)
            or (hi is not None and value > hi)
        ):
            self.fail(f"{self._where(key)} = {value} is outside [{lo}, {hi}]")
            return stand_in
        return value

    def strings(self, key: str) -> tuple[str, ...]:
        value = self.get(key)
        if value is _MISSING:
            return ()
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            self.fail(f"{self._where(key)} must be a list of joint names, got {value!r}")
            return ()
        return tuple(value)

    def angles(self, lo: float | None = None) -> dict[str, float]:
        """The table's ``joint = value`` entries; a bad value is reported and left out."""
        out = {}
        for key in self.table:
            before = len(self.errors)
            value = self.number(key, lo=lo)
            if len(self.errors) == before:
                out[key] = value
        return out


def _joint_table(actuators: _Fields, key: str) -> dict[str, float]:
    """A per-joint table ``{default = x, joint = y}`` (or a bare number) of non-negative
    values; a bad value is reported and left out."""
    table = actuators.table.get(key, {})
    if isinstance(table, int | float) and not isinstance(table, bool):
        table = {"default": table}
    if not isinstance(table, dict):
        actuators.fail(
            f"{actuators.path}: field 'actuators.{key}' must be a number or a table of joint "
            f"name -> value, got {table!r}"
        )
        return {}
    fields = _Fields(actuators.path, table, f"actuators.{key}.", actuators.errors)
    return fields.angles(lo=0.0)


def add_robot_argument(parser: argparse.ArgumentParser) -> None:
    """The ``--robot`` option every command shares: a config file or a built-in robot."""
    parser.add_argument(
        "--robot",
        default=None,
        metavar="CONFIG",
        help="robot config TOML, or a built-in robot by name: "
        + ", ".join(builtin_robots())
        + " (default: purple)",
    )


def add_robot_config_argument(parser: argparse.ArgumentParser) -> None:
    """The positional ``CONFIG`` of the ``robot`` commands: a config file or a built-in."""
    parser.add_argument(
        "config",
        metavar="CONFIG",
        help="robot config TOML, or a built-in robot by name: " + ", ".join(builtin_robots()),
    )


def builtin_robots() -> tuple[str, ...]:
    """The short names of the robots shipped with armswing (``purple``, ``minibiped``,
    ``romeo``)."""
    return tuple(
        sorted(p.parent.name for p in ROBOTS_DIR.glob("*/*.toml") if p.stem == p.parent.name)
    )


def resolve_robot(name_or_path: str | Path | None) -> Path:
    """A robot config path from a path, a built-in robot's short name, or None (Purple)."""
    if name_or_path is None:
        return DEFAULT_ROBOT
    text = str(name_or_path)
    if text in builtin_robots():
        return ROBOTS_DIR / text / f"{text}.toml"
    return Path(name_or_path)


def load_robot_config(path: str | Path | None = None) -> RobotConfig:
    """Read and check a robot config TOML file (default: Purple).

    Raises:
        ConfigError: the file is missing, not TOML, or a field is missing or has a wrong
            type: the first bad field (and how many more there are).
    """
    config, errors = read_robot_config(path)
    if errors:
        more = len(errors) - 1
        if more == 0:
            raise errors[0]
        raise ConfigError(
            f"{errors[0]} (and {more} more bad field{'s' if more > 1 else ''}: "
            f"'armswing robot check {config.source_path}' lists them all)"
        )
    return config


def read_robot_config(path: str | Path | None = None) -> tuple[RobotConfig, list[ConfigError]]:
    """A robot config and every bad field of it, in one pass (``armswing robot check``).

    A bad field is reported and stands in as a harmless value (``""``, ``0``, empty), so the
    config is fit only for the checks that do not read the bad fields.

    Raises:
        ConfigError: the file is missing or not TOML (nothing else can be read).
    """
    path = resolve_robot(path)
    if not path.is_file():
        raise ConfigError(
            f"robot config '{path}' does not exist: expected a TOML file or a built-in robot "
            f"name ({', '.join(builtin_robots())})"
        )
    try:
        with path.open("rb") as f:
            raw = tomllib.load(f)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"robot config '{path}' is not valid TOML: {e}") from None
    top = _Fields(path, raw)
    model_path, package_dirs = _model_fields(top)
    frames = top.sub("frames")
    contact = top.sub("contact")
    arms = top.sub("arms")
    actuators = top.sub("actuators", required=False)
    armature = _joint_table(actuators, "armature_kg_m2")
    armature_default = armature.pop("default", 0.0)
    swing = arms.strings("swing_joints")
    before = len(top.errors)
    arm_joints = arms.strings("joints")
    missing_swing = [j for j in swing if j not in arm_joints]
    if missing_swing and len(top.errors) == before:  # against a bad 'arms.joints', no use
        arms.fail(
            f"{path}: field 'arms.swing_joints' names {missing_swing} which are not in 'arms.joints'"
        )
    config = RobotConfig(
        name=top.string("name"),
        source_path=path.resolve(),
        model_path=model_path,
        torso_frame=frames.string("torso"),
        foot_frames=(frames.string("left_foot"), frames.string("right_foot")),
        corners_in_foot_m=_corners(contact),
        friction=contact.number("friction", lo=0.0, hi=5.0),
        arm_joints=arm_joints,
        swing_joints=swing,
        armature_kg_m2=armature,
        armature_default_kg_m2=armature_default,
        torque_limit_nm=_joint_table(actuators, "peak_torque_nm"),
        speed_limit_rad_s=_joint_table(actuators, "max_speed_rad_s"),
        torque_speed_knee=actuators.number("torque_speed_knee", default=1.0, lo=0.0, hi=1.0),
        postures=_postures(top),
        package_dirs=package_dirs,
    )
    return config, top.errors


def _model_fields(top: _Fields) -> tuple[Path, tuple[Path, ...]]:
    """The model file (``model = "file"`` or ``[model] file``) and ``[model] package_dirs``;
    a bad model field stands in as the config file's directory."""
    path = top.path
    package_dirs: tuple[Path, ...] = ()
    if isinstance(top.table.get("model"), dict):
        model_table = top.sub("model")
        model_field = "model.file"
        model_rel = model_table.string("file")
        dirs = model_table.table.get("package_dirs", [])
        if not isinstance(dirs, list) or not all(isinstance(d, str) and d for d in dirs):
            top.fail(
                f"{path}: field 'model.package_dirs' must be a list of directories (relative to "
                f"the config file), got {dirs!r}"
            )
        else:
            package_dirs = tuple((path.parent / d).resolve() for d in dirs)
    else:
        model_field = "model"
        model_rel = top.string("model")
    if not model_rel:
        return path.parent.resolve(), package_dirs
    if Path(model_rel).suffix.lower() not in MODEL_SUFFIXES:
        top.fail(
            f"{path}: field '{model_field}' = {model_rel!r} must be a URDF (.urdf) or MJCF (.xml) "
            "file"
        )
        return path.parent.resolve(), package_dirs
    return (path.parent / model_rel).resolve(), package_dirs


def _corners(contact: _Fields) -> np.ndarray:
    """``contact.corners_in_foot_m``: (n >= 3, 3) points; a bad one stands in as (0, 3)."""
    given = contact.get("corners_in_foot_m")
    if given is _MISSING:
        return np.zeros((0, 3))
    try:
        corners = np.asarray(np.asarray(given, dtype=object).tolist(), dtype=float)
    except (TypeError, ValueError):
        corners = np.zeros((0,))
    if corners.ndim != 2 or corners.shape[1] != 3 or corners.shape[0] < 3:
        contact.fail(
            f"{contact.path}: field 'contact.corners_in_foot_m' must be a list of at least 3 "
            f"[x, y, z] points in metres, got {given!r}"
        )
        return np.zeros((0, 3))
    return corners


def _postures(top: _Fields) -> dict[str, dict[str, float]]:
    """``[postures.*]``: ``standing``, ``crouch`` and ``extended`` first, then the others."""
    table = top.sub("postures")
    postures = {}
    for name in ("standing", "crouch", "extended"):
        postures[name] = table.sub(name).angles()
    for name in table.table:
        if name not in postures:
            postures[name] = table.sub(name).angles()
    return postures
