"""Shared steps of the scripts that write a robot's URDF from ``example-robot-data``.

``armswing.robots.romeo.generate`` and ``armswing.robots.icub.generate`` each read a URDF
of the ``example-robot-data`` package and write a copy that MuJoCo can read: every COLLADA
(``.dae``) mesh replaced by a box, the bounding box in the link frame of the link's
collision mesh (read by Pinocchio, whose mesh loader reads COLLADA), and fixed links
added, such as a frame at the centre of each sole. This module holds what the two do
alike; what belongs to one robot (inertia fixes, angle snapping, a turned root, ...) stays
in its script.

A script's ``urdf_text`` reads the source with :func:`read_source` (meshes already boxes),
edits the tree, adds frames with :func:`add_fixed_link` (a sole centre with
:func:`add_sole_centre`) and serialises it with :func:`urdf_document`; its ``main`` is
:func:`generator_main`.
"""

from __future__ import annotations

import argparse
import sysconfig
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin

SOLE_BAND_M = 0.002  # mesh vertices this close above a foot's lowest one are its flat sole


def default_share_dir() -> Path:
    """Where ``pip install example-robot-data`` puts the package (``cmeel.prefix/share``)."""
    return Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share"


def find_source(share: Path | None, in_share: str) -> tuple[Path, Path]:
    """The share directory (``share``, or :func:`default_share_dir` if None) and the source
    URDF ``in_share`` below it; exits with a hint to install the package if it is missing."""
    share = share or default_share_dir()
    source = share / in_share
    if not source.is_file():
        raise SystemExit(
            f"{source} does not exist: install example-robot-data (pip install "
            "example-robot-data) or give --share DIR"
        )
    return share, source


def collision_points(
    urdf: Path, share: Path, mesh_rotation: Callable[[Path], np.ndarray] | None = None
) -> dict[str, np.ndarray]:
    """Per link, the vertices (n, 3) of its collision meshes in the link frame [m].

    The meshes are found below ``share`` (the package directories of ``urdf``'s
    ``package://`` paths). ``mesh_rotation``, if given, maps a mesh file's path to the
    rotation (3, 3) from the file's coordinates to the URDF's mesh frame, applied to the
    vertices (after the URDF's scale) before the mesh's origin.
    """
    model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        geometry = pin.buildGeomFromUrdf(model, str(urdf), pin.COLLISION, [str(share)])
    out: dict[str, np.ndarray] = {}
    for obj in geometry.geometryObjects:
        frame = model.frames[obj.parentFrame]
        points = np.asarray(obj.geometry.vertices()) * obj.meshScale
        if mesh_rotation is not None:
            points = points @ mesh_rotation(Path(obj.meshPath)).T
        in_link = frame.placement.actInv(obj.placement)  # geometry frame in the link frame
        points = points @ in_link.rotation.T + in_link.translation
        out[frame.name] = np.vstack([out[frame.name], points]) if frame.name in out else points
    return out


def replace_meshes(root: ET.Element, points: dict[str, np.ndarray]) -> None:
    """Replace, in place, every ``<mesh>`` of a link's visual and collision geometry by a
    ``<box>``: the bounding box of ``points[link]`` (the link's collision-mesh vertices in
    the link frame [m], :func:`collision_points`), the element's origin set to the box
    centre in the link frame, with no rotation (whatever origin the mesh had)."""
    for link in root.findall("link"):
        name = link.get("name", "")
        for element in (*link.findall("visual"), *link.findall("collision")):
            geometry = element.find("geometry")
            mesh = None if geometry is None else geometry.find("mesh")
            if geometry is None or mesh is None:
                continue
            lower, upper = points[name].min(axis=0), points[name].max(axis=0)
            origin = element.find("origin")
            if origin is None:
                origin = ET.Element("origin")
                element.insert(0, origin)
            origin.set("rpy", "0 0 0")
            origin.set("xyz", _numbers((lower + upper) / 2.0))
            geometry.remove(mesh)
            ET.SubElement(geometry, "box", size=_numbers(upper - lower))


def read_source(
    share: Path | None, in_share: str, mesh_rotation: Callable[[Path], np.ndarray] | None = None
) -> tuple[ET.Element, dict[str, np.ndarray]]:
    """The source URDF ``in_share`` below ``share`` (:func:`find_source`) as an XML tree
    with its meshes replaced by boxes (:func:`replace_meshes`), and per link the vertices
    (n, 3) of its collision meshes in the link frame [m] (:func:`collision_points`, with
    ``mesh_rotation``)."""
    share, source = find_source(share, in_share)
    points = collision_points(source, share, mesh_rotation)
    root = ET.parse(source).getroot()
    replace_meshes(root, points)
    return root, points


def sole_centre(points: np.ndarray, band_m: float = SOLE_BAND_M) -> np.ndarray:
    """The sole centre of a foot's mesh vertices (n, 3) [m] (in a frame with z up): the
    middle of the x-y box of those within ``band_m`` of the lowest (the flat sole, without
    a rounded toe and heel), at the lowest z."""
    z = points[:, 2].min()
    sole = points[points[:, 2] < z + band_m]
    lower, upper = sole.min(axis=0), sole.max(axis=0)
    return np.array([(lower[0] + upper[0]) / 2.0, (lower[1] + upper[1]) / 2.0, z])


def sole_centre_placement(
    points: np.ndarray, sole: pin.SE3 | None = None, band_m: float = SOLE_BAND_M
) -> pin.SE3:
    """The placement, in the foot link frame, of a frame at the sole centre of the foot's
    mesh vertices ``points`` (n, 3) [m, foot link frame], with the axes of ``sole``.

    ``sole`` is a frame of the foot with z up (the robot's own sole frame), as a placement
    in the foot link frame; None is the foot link frame itself. The centre is
    :func:`sole_centre` of the vertices seen in ``sole``: in the plane of the lowest vertex
    along its z, at the middle of the box of those less than ``band_m`` above it.
    """
    if sole is None:
        sole = pin.SE3.Identity()
    in_sole = (points - sole.translation) @ sole.rotation
    return pin.SE3(sole.rotation, sole.act(sole_centre(in_sole, band_m)))


def add_fixed_link(root: ET.Element, parent: str, child: str, placement: pin.SE3) -> None:
    """Append to ``root`` a massless link ``child`` and a fixed joint ``<child>_joint``
    that holds it on the link ``parent`` at ``placement`` (the child frame in the parent
    link frame; translation [m] to 6 significant digits, roll-pitch-yaw [rad] to 9)."""
    ET.SubElement(root, "link", name=child)
    joint = ET.SubElement(root, "joint", name=f"{child}_joint", type="fixed")
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    ET.SubElement(
        joint, "origin", rpy=_rpy(placement.rotation), xyz=_numbers(placement.translation)
    )


def add_sole_centre(
    root: ET.Element,
    foot: str,
    child: str,
    points: np.ndarray,
    sole: pin.SE3 | None = None,
    band_m: float = SOLE_BAND_M,
) -> None:
    """Append to ``root`` a fixed link ``child`` on the link ``foot`` at the sole centre of
    the foot's mesh vertices ``points`` (n, 3) [m, foot link frame], with the axes of
    ``sole`` (a placement in the foot link frame, z up; None: the foot link frame's axes):
    :func:`sole_centre_placement`, :func:`add_fixed_link`."""
    add_fixed_link(root, foot, child, sole_centre_placement(points, sole, band_m))


def urdf_document(root: ET.Element, header: str) -> str:
    """The text of the URDF file of ``root``: an XML declaration, then the tree indented
    by two spaces, with ``header`` as a comment before the first element."""
    root.insert(0, ET.Comment(header))
    ET.indent(root, space="  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def generator_main(
    argv: list[str] | None, doc: str, output: Path, urdf_text: Callable[[Path | None], str]
) -> None:
    """The command line of a generate script: ``[--share DIR]`` (the directory holding
    ``example-robot-data/``), described by the first line of ``doc``; writes
    ``urdf_text(DIR)`` (DIR None without the option) to ``output``."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument(
        "--share",
        type=Path,
        default=None,
        help="directory holding example-robot-data/ (default: this Python's cmeel.prefix/share)",
    )
    args = parser.parse_args(argv)
    output.write_text(urdf_text(args.share))


def _numbers(values: np.ndarray) -> str:
    """URDF text of a vector [m]: the values rounded to 1e-6, to 6 significant digits."""
    return " ".join(f"{v:.6g}" for v in np.round(values, 6) + 0.0)


def _rpy(rotation: np.ndarray) -> str:
    """URDF ``rpy`` text [rad] of a rotation (3, 3): rounded to 1e-9, 9 significant digits."""
    return " ".join(f"{v:.9g}" for v in np.round(pin.rpy.matrixToRpy(rotation), 9) + 0.0)
