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


class _Fields:
    """Typed access to a TOML table that raises :class:`ConfigError` naming the field."""

    def __init__(self, path: Path, table: dict[str, Any], prefix: str = "") -> None:
        self.path = path
        self.table = table
        self.prefix = prefix

    def _where(self, key: str) -> str:
        return f"{self.path}: field '{self.prefix}{key}'"

    def get(self, key: str, default: Any = None) -> Any:
        if key not in self.table:
            if default is None:
                raise ConfigError(f"{self._where(key)} is missing")
            return default
        return self.table[key]

    def sub(self, key: str, required: bool = True) -> _Fields:
        value = self.table.get(key, None if required else {})
        if value is None:
            raise ConfigError(
                f"{self._where(key)} is missing: expected a table [{self.prefix}{key}]"
            )
        if not isinstance(value, dict):
            raise ConfigError(f"{self._where(key)} must be a table, got {type(value).__name__}")
        return _Fields(self.path, value, f"{self.prefix}{key}.")

    def string(self, key: str) -> str:
        value = self.get(key)
        if not isinstance(value, str) or not value:
            raise ConfigError(f"{self._where(key)} must be a non-empty string, got {value!r}")
        return value

    def number(
        self,
        key: str,
        default: float | None = None,
        lo: float | None = None,
        hi: float | None = None,
    ) -> float:
        value = self.get(key, default)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{self._where(key)} must be a number, got {value!r}")
        value = float(value)
        if (
            not np.isfinite(value)
            or (lo is not None and value < lo)
            or (hi is not None and value > hi)
        ):
            raise ConfigError(f"{self._where(key)} = {value} is outside [{lo}, {hi}]")
        return value

    def strings(self, key: str) -> tuple[str, ...]:
        value = self.get(key)
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise ConfigError(f"{self._where(key)} must be a list of joint names, got {value!r}")
        return tuple(value)

    def angles(self) -> dict[str, float]:
        out = {}
        for key in self.table:
            out[key] = self.number(key)
        return out


def _joint_table(path: Path, actuators: _Fields, key: str) -> dict[str, float]:
    """A per-joint table ``{default = x, joint = y}`` (or a bare number) of non-negative values."""
    table = actuators.table.get(key, {})
    if isinstance(table, int | float) and not isinstance(table, bool):
        table = {"default": table}
    if not isinstance(table, dict):
        raise ConfigError(
            f"{path}: field 'actuators.{key}' must be a number or a table of joint name -> "
            f"value, got {table!r}"
        )
    fields = _Fields(path, table, f"actuators.{key}.")
    return {k: fields.number(k, lo=0.0) for k in table}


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
        ConfigError: the file is missing, not TOML, or a field is missing or has a wrong type.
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
    package_dirs: tuple[Path, ...] = ()
    if isinstance(raw.get("model"), dict):
        model_table = top.sub("model")
        model_field = "model.file"
        model_rel = model_table.string("file")
        dirs = model_table.table.get("package_dirs", [])
        if not isinstance(dirs, list) or not all(isinstance(d, str) and d for d in dirs):
            raise ConfigError(
                f"{path}: field 'model.package_dirs' must be a list of directories (relative to "
                f"the config file), got {dirs!r}"
            )
        package_dirs = tuple((path.parent / d).resolve() for d in dirs)
    else:
        model_field = "model"
        model_rel = top.string("model")
    model_path = (path.parent / model_rel).resolve()
    if model_path.suffix.lower() not in MODEL_SUFFIXES:
        raise ConfigError(
            f"{path}: field '{model_field}' = {model_rel!r} must be a URDF (.urdf) or MJCF (.xml) "
            "file"
        )
    frames = top.sub("frames")
    contact = top.sub("contact")
    corners = np.asarray(contact.get("corners_in_foot_m"), dtype=object)
    try:
        corners_f = np.asarray(corners.tolist(), dtype=float)
    except (TypeError, ValueError):
        corners_f = np.zeros((0,))
    if corners_f.ndim != 2 or corners_f.shape[1] != 3 or corners_f.shape[0] < 3:
        raise ConfigError(
            f"{path}: field 'contact.corners_in_foot_m' must be a list of at least 3 [x, y, z] "
            f"points in metres, got {contact.get('corners_in_foot_m')!r}"
        )
    arms = top.sub("arms")
    actuators = top.sub("actuators", required=False)
    armature = _joint_table(path, actuators, "armature_kg_m2")
    armature_default = armature.pop("default", 0.0)
    postures_table = top.sub("postures")
    postures = {}
    for name in ("standing", "crouch", "extended"):
        postures[name] = postures_table.sub(name).angles()
    for name in postures_table.table:
        if name not in postures:
            postures[name] = postures_table.sub(name).angles()
    swing = arms.strings("swing_joints")
    arm_joints = arms.strings("joints")
    missing_swing = [j for j in swing if j not in arm_joints]
    if missing_swing:
        raise ConfigError(
            f"{path}: field 'arms.swing_joints' names {missing_swing} which are not in 'arms.joints'"
        )
    return RobotConfig(
        name=top.string("name"),
        source_path=path.resolve(),
        model_path=model_path,
        torso_frame=frames.string("torso"),
        foot_frames=(frames.string("left_foot"), frames.string("right_foot")),
        corners_in_foot_m=corners_f,
        friction=contact.number("friction", lo=0.0, hi=5.0),
        arm_joints=arm_joints,
        swing_joints=swing,
        armature_kg_m2=armature,
        armature_default_kg_m2=armature_default,
        torque_limit_nm=_joint_table(path, actuators, "peak_torque_nm"),
        speed_limit_rad_s=_joint_table(path, actuators, "max_speed_rad_s"),
        torque_speed_knee=actuators.number("torque_speed_knee", default=1.0, lo=0.0, hi=1.0),
        postures=postures,
        package_dirs=package_dirs,
    )
