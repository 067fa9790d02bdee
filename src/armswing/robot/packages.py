"""Mesh files of a robot model: ``package://`` URIs and where MuJoCo looks for each mesh.

A URDF exported from ROS names its meshes ``package://NAME/path/in/package.stl``.
armswing resolves ``NAME`` through the robot config's ``[model] package_dirs`` (paths
relative to the config file), then the ``ROS_PACKAGE_PATH`` environment variable
(colon-separated); each of these directories contains package folders, so the mesh is
``DIR/NAME/path/in/package.stl`` for the first ``DIR`` where that file exists.

Pinocchio's kinematic model (:mod:`armswing.robot.robot`) reads no mesh, so only the
MuJoCo side needs the resolution (:func:`resolve_package_meshes`, used by
:func:`armswing.robot.mujoco_model.build_mujoco_spec`). A model without ``package://``
meshes is left exactly as MuJoCo reads it.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco

PACKAGE_SCHEME = "package://"
ROS_PACKAGE_PATH = "ROS_PACKAGE_PATH"


@dataclass(frozen=True)
class MeshFile:
    """Where one mesh of a MuJoCo spec is, or was looked for.

    Attributes:
        name: The mesh's name in the spec.
        file: Its file as the model gives it (a path or a ``package://`` URI).
        resolved: The file found, or None when none exists.
        searched: The candidate files looked at, in order.
    """

    name: str
    file: str
    resolved: Path | None
    searched: tuple[Path, ...]

    @property
    def is_package(self) -> bool:
        return self.file.startswith(PACKAGE_SCHEME)


def package_search_dirs(
    package_dirs: Sequence[Path], environ: Mapping[str, str] | None = None
) -> tuple[Path, ...]:
    """The directories searched for ``package://NAME``: the config's, then ``ROS_PACKAGE_PATH``'s."""
    env = os.environ if environ is None else environ
    ros = [Path(p) for p in env.get(ROS_PACKAGE_PATH, "").split(os.pathsep) if p]
    return (*package_dirs, *ros)


def resolve_package_uri(
    uri: str, search_dirs: Sequence[Path]
) -> tuple[Path | None, tuple[Path, ...]]:
    """The file of ``package://NAME/rest`` (first ``DIR/NAME/rest`` that exists) and the candidates."""
    name, _, rest = uri[len(PACKAGE_SCHEME) :].partition("/")
    candidates = tuple(Path(d) / name / rest for d in search_dirs)
    for candidate in candidates:
        if candidate.is_file():
            return candidate.resolve(), candidates
    return None, candidates


def _mesh_base_dir(spec: mujoco.MjSpec) -> Path:
    meshdir = Path(spec.compiler.meshdir)
    return meshdir if meshdir.is_absolute() else Path(spec.modelfiledir) / meshdir


def _locate(name: str, file: str, base: Path, search_dirs: Sequence[Path]) -> MeshFile:
    if file.startswith(PACKAGE_SCHEME):
        resolved, searched = resolve_package_uri(file, search_dirs)
    else:
        path = Path(file)
        candidate = path if path.is_absolute() else base / path
        resolved = candidate if candidate.is_file() else None
        searched = (candidate,)
    return MeshFile(name, file, resolved, searched)


def mesh_files(spec: mujoco.MjSpec, search_dirs: Sequence[Path]) -> list[MeshFile]:
    """Every file-backed mesh of ``spec``, resolved as MuJoCo does (``package://`` as above).

    A relative path is relative to the compiler's ``meshdir``, itself relative to the
    model file's directory unless absolute.
    """
    base = _mesh_base_dir(spec)
    return [_locate(m.name, m.file, base, search_dirs) for m in spec.meshes if m.file]


def resolve_package_meshes(spec: mujoco.MjSpec, search_dirs: Sequence[Path]) -> list[MeshFile]:
    """Point each ``package://`` mesh of ``spec`` at its file; return those that do not resolve.

    Meshes given by a plain path are not touched (MuJoCo opens them itself).
    """
    unresolved = []
    base = _mesh_base_dir(spec)
    for mesh in spec.meshes:
        if not mesh.file.startswith(PACKAGE_SCHEME):
            continue
        found = _locate(mesh.name, mesh.file, base, search_dirs)
        if found.resolved is None:
            unresolved.append(found)
        else:
            mesh.file = str(found.resolved)
    return unresolved


def describe_unresolved(mesh: MeshFile) -> str:
    """One line: the mesh file, what was searched, and what to set."""
    searched = ", ".join(str(p) for p in mesh.searched) or "nothing"
    if mesh.is_package:
        package = mesh.file[len(PACKAGE_SCHEME) :].partition("/")[0]
        return (
            f"mesh '{mesh.name}' file '{mesh.file}' does not resolve: searched {searched} "
            f"([model] package_dirs, then {ROS_PACKAGE_PATH}); add the directory that contains "
            f"the package folder '{package}' to [model] package_dirs"
        )
    return (
        f"mesh '{mesh.name}' file '{mesh.file}' does not exist: searched {searched} (relative to "
        "the model file's directory and its meshdir); fix the path in the model file"
    )
