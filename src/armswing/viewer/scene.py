"""The scene of the browser views: the robot's geoms from its compiled MuJoCo model,
the config's markers from Pinocchio, the floor (:class:`RobotScene`)."""

from __future__ import annotations

import re
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np
import pinocchio as pin

from armswing.errors import ArmswingError
from armswing.robot.mujoco_model import CORNER_SPHERE_RADIUS_M, IndexMap, mujoco_state_from_pin
from armswing.robot.robot import Robot

if TYPE_CHECKING:
    import viser

#: The three postures every config has, listed first in the page's drop-down.
MAIN_POSTURES = ("standing", "crouch", "extended")
#: Default opacity of the robot's geoms, so that the CoM and frames inside show through.
ROBOT_OPACITY = 0.6

#: Marker colours (RGB 0..255).
CORNER_RGB = (230, 40, 40)
SOLE_OUTLINE_RGB = (230, 40, 40)
COM_RGB = (250, 190, 0)
SWING_AXIS_RGB = (230, 0, 200)
FLOOR_CELL_RGB = (190, 195, 205)
FLOOR_SECTION_RGB = (120, 125, 140)


class ShowError(ArmswingError):
    """The viewer could not be served or its screenshot not taken."""


# ------------------------------------------------------------------------- geometry
@dataclass(frozen=True)
class GeomShape:
    """One geom of the MuJoCo model, as the page draws it.

    Attributes:
        geom_id: The MuJoCo geom.
        body_id: The MuJoCo body carrying it.
        kind: ``"box"``, ``"sphere"`` or ``"mesh"`` (capsules, cylinders, ellipsoids and
            meshes are drawn as triangle meshes).
        size: Box: full edge lengths (3,) [m]; sphere: (radius,) [m]; mesh: empty.
        vertices: Mesh vertices (n, 3) in the geom frame [m] (empty unless ``kind`` is mesh).
        faces: Mesh triangles (m, 3), vertex indices (empty unless ``kind`` is mesh).
        position_in_body_m: Geom position in its body frame (3,) [m].
        wxyz_in_body: Geom orientation in its body frame, quaternion (w, x, y, z).
        rgb: Colour, 0..255.
        alpha: Opacity of the model's colour, 0..1.
    """

    geom_id: int
    body_id: int
    kind: str
    size: np.ndarray
    vertices: np.ndarray
    faces: np.ndarray
    position_in_body_m: np.ndarray
    wxyz_in_body: np.ndarray
    rgb: tuple[int, int, int]
    alpha: float


def _mesh_of(model: mujoco.MjModel, geom: int) -> tuple[np.ndarray, np.ndarray] | None:
    """Triangle mesh (vertices, faces) of a capsule, cylinder, ellipsoid or mesh geom."""
    import trimesh  # a dependency of viser

    kind = int(model.geom_type[geom])
    size = model.geom_size[geom]
    types = mujoco.mjtGeom
    if kind == types.mjGEOM_MESH:
        mesh = int(model.geom_dataid[geom])
        v0, nv = int(model.mesh_vertadr[mesh]), int(model.mesh_vertnum[mesh])
        f0, nf = int(model.mesh_faceadr[mesh]), int(model.mesh_facenum[mesh])
        return (
            np.array(model.mesh_vert[v0 : v0 + nv], dtype=np.float32),
            np.array(model.mesh_face[f0 : f0 + nf], dtype=np.int32),
        )
    if kind == types.mjGEOM_CAPSULE:
        # MuJoCo: radius size[0], half-length of the cylinder part size[1], along z.
        tm = trimesh.creation.capsule(height=2.0 * size[1], radius=size[0], count=[16, 16])
    elif kind == types.mjGEOM_CYLINDER:
        tm = trimesh.creation.cylinder(radius=size[0], height=2.0 * size[1], sections=24)
    elif kind == types.mjGEOM_ELLIPSOID:
        tm = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
        tm.vertices = np.asarray(tm.vertices) * size[:3]
    else:
        return None
    return np.asarray(tm.vertices, dtype=np.float32), np.asarray(tm.faces, dtype=np.int32)


def robot_shapes(model: mujoco.MjModel) -> list[GeomShape]:
    """The geoms the page draws: every geom but planes (the floor is drawn as a grid),
    height fields, invisible ones (alpha 0) and armswing's own contact spheres (the sole
    corners are drawn as markers)."""
    out = []
    types = mujoco.mjtGeom
    empty = np.zeros((0, 3))
    for g in range(model.ngeom):
        kind = int(model.geom_type[g])
        name = model.geom(g).name
        if kind in (types.mjGEOM_PLANE, types.mjGEOM_HFIELD) or name.startswith(
            "armswing_contact_"
        ):
            continue
        material = int(model.geom_matid[g])
        rgba = model.mat_rgba[material] if material >= 0 else model.geom_rgba[g]
        if rgba[3] <= 0.0:
            continue
        vertices, faces = empty, np.zeros((0, 3), dtype=np.int32)
        size = np.zeros(0)
        if kind == types.mjGEOM_BOX:
            shape, size = "box", 2.0 * np.array(model.geom_size[g])
        elif kind == types.mjGEOM_SPHERE:
            shape, size = "sphere", np.array(model.geom_size[g][:1])
        else:
            mesh = _mesh_of(model, g)
            if mesh is None:
                continue
            shape, (vertices, faces) = "mesh", mesh
        out.append(
            GeomShape(
                geom_id=g,
                body_id=int(model.geom_bodyid[g]),
                kind=shape,
                size=size,
                vertices=vertices,
                faces=faces,
                position_in_body_m=np.array(model.geom_pos[g]),
                wxyz_in_body=np.array(model.geom_quat[g]),
                rgb=(int(255 * rgba[0]), int(255 * rgba[1]), int(255 * rgba[2])),
                alpha=float(rgba[3]),
            )
        )
    return out


# -------------------------------------------------------------------------- markers
@dataclass(frozen=True)
class Markers:
    """Where the config's frames and the CoM are at one configuration (world frame).

    Attributes:
        foot_position_m: (2, 3) left and right foot (sole) frame origins [m].
        foot_wxyz: (2, 4) their orientations, quaternion (w, x, y, z).
        corners_m: (2, n, 3) the sole corners of each foot [m].
        torso_position_m: (3,) torso frame origin [m].
        torso_wxyz: (4,) its orientation.
        com_m: (3,) whole-body centre of mass [m].
        swing_anchor_m: (k, 3) a point on each swing joint's axis [m].
        swing_axis: (k, 3) each swing joint's unit axis.
    """

    foot_position_m: np.ndarray
    foot_wxyz: np.ndarray
    corners_m: np.ndarray
    torso_position_m: np.ndarray
    torso_wxyz: np.ndarray
    com_m: np.ndarray
    swing_anchor_m: np.ndarray
    swing_axis: np.ndarray


def _wxyz(rotation: np.ndarray) -> np.ndarray:
    x, y, z, w = pin.Quaternion(rotation).coeffs()
    return np.array([w, x, y, z])


class RobotPoser:
    """Poses of the MuJoCo bodies and the config's markers at a Pinocchio configuration."""

    def __init__(self, robot: Robot, model: mujoco.MjModel, imap: IndexMap) -> None:
        self.robot = robot
        self.model = model
        self.imap = imap
        self.data = mujoco.MjData(model)
        self.pin_data = robot.model.createData()
        self.swing_joint_ids = [model.joint(n).id for n in robot.config.swing_joints]
        self._zero_v = np.zeros(robot.model.nv)
        self._lock = threading.Lock()

    def height_m(self, geom_ids: Sequence[int]) -> float:
        """Height of the robot in its first posture (the top of its geoms' bounding spheres
        above the floor) [m], at least 0.2 m: the scale of the markers and the camera."""
        names = posture_order(self.robot.posture_names())
        q = self.robot.posture(names[0]) if names else pin.neutral(self.robot.model)
        self.pose(q)
        ids = np.asarray(geom_ids, dtype=int)
        if ids.size == 0:
            return 1.0
        top = self.data.geom_xpos[ids, 2] + self.model.geom_rbound[ids]
        return max(float(np.max(top)), 0.2)

    def pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, Markers]:
        """``(xpos (nbody, 3), xquat (nbody, 4), markers)`` at Pinocchio configuration ``q``."""
        robot, model, data = self.robot, self.model, self.data
        with self._lock:
            qpos, _ = mujoco_state_from_pin(self.imap, q, self._zero_v, model.nq, model.nv)
            data.qpos[:] = qpos
            mujoco.mj_kinematics(model, data)
            pin.framesForwardKinematics(robot.model, self.pin_data, q)
            com = np.array(pin.centerOfMass(robot.model, self.pin_data, q))
            feet = [self.pin_data.oMf[f] for f in robot.foot_frame_ids]
            torso = self.pin_data.oMf[robot.torso_frame_id]
            corners = np.array(
                [[foot.act(c) for c in robot.config.corners_in_foot_m] for foot in feet]
            )
            markers = Markers(
                foot_position_m=np.array([f.translation for f in feet]),
                foot_wxyz=np.array([_wxyz(f.rotation) for f in feet]),
                corners_m=corners,
                torso_position_m=np.array(torso.translation),
                torso_wxyz=_wxyz(torso.rotation),
                com_m=com,
                swing_anchor_m=np.array(data.xanchor[self.swing_joint_ids]).reshape(-1, 3),
                swing_axis=np.array(data.xaxis[self.swing_joint_ids]).reshape(-1, 3),
            )
            return np.array(data.xpos), np.array(data.xquat), markers


def sole_outline(corners_in_foot_m: np.ndarray) -> np.ndarray:
    """(n, 2, 3) segments of the sole's outline: the corners in order around their centre
    (in the foot's x-y plane), each joined to the next."""
    corners = np.asarray(corners_in_foot_m, dtype=float)
    centre = corners.mean(axis=0)
    order = np.argsort(np.arctan2(corners[:, 1] - centre[1], corners[:, 0] - centre[0]))
    ring = corners[order]
    return np.stack([ring, np.roll(ring, -1, axis=0)], axis=1)


def _node_name(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]", "_", text) or "_"


# ---------------------------------------------------------------------------- scene
class RobotScene:
    """The robot and its markers in a viser scene; :meth:`set_configuration` moves them."""

    def __init__(
        self,
        server: viser.ViserServer,
        robot: Robot,
        model: mujoco.MjModel,
        imap: IndexMap,
        opacity: float = ROBOT_OPACITY,
    ) -> None:
        self.server = server
        self.poser = RobotPoser(robot, model, imap)
        scene = server.scene
        cfg = robot.config
        self.shapes = robot_shapes(model)
        size_m = self.poser.height_m([s.geom_id for s in self.shapes])
        self.size_m = size_m
        bodies = sorted(
            {s.body_id for s in self.shapes}
            | {int(model.jnt_bodyid[j]) for j in self.poser.swing_joint_ids}
        )
        self.body_nodes: dict[int, Any] = {}
        for b in bodies:
            name = model.body(b).name or f"body{b}"
            self.body_nodes[b] = scene.add_frame(f"/robot/{_node_name(name)}", show_axes=False)
        self.geom_handles: list[Any] = []
        for s in self.shapes:
            parent = self.body_nodes[s.body_id].name
            name = f"{parent}/geom{s.geom_id}"
            position, wxyz = s.position_in_body_m, s.wxyz_in_body
            alpha = s.alpha * opacity
            h: Any
            if s.kind == "box":
                h = scene.add_box(
                    name,
                    color=s.rgb,
                    dimensions=(float(s.size[0]), float(s.size[1]), float(s.size[2])),
                    opacity=alpha,
                    position=position,
                    wxyz=wxyz,
                )
            elif s.kind == "sphere":
                h = scene.add_icosphere(
                    name,
                    radius=float(s.size[0]),
                    color=s.rgb,
                    opacity=alpha,
                    position=position,
                    wxyz=wxyz,
                )
            else:
                h = scene.add_mesh_simple(
                    name,
                    s.vertices,
                    s.faces,
                    color=s.rgb,
                    opacity=alpha,
                    position=position,
                    wxyz=wxyz,
                )
            self.geom_handles.append((h, s.alpha))
        # Swing joint axes: arrows from the anchor along the axis, fixed in the joint's body.
        axis_len = 0.15 * size_m
        self.marker_handles: list[Any] = []
        for name, j in zip(cfg.swing_joints, self.poser.swing_joint_ids, strict=True):
            body = self.body_nodes[int(model.jnt_bodyid[j])].name
            anchor = np.array(model.jnt_pos[j])
            axis = np.array(model.jnt_axis[j]) / np.linalg.norm(model.jnt_axis[j])
            points = np.array([[anchor, anchor + axis_len * axis]], dtype=np.float32)
            self.marker_handles.append(
                scene.add_arrows(
                    f"{body}/swing_axis_{_node_name(name)}",
                    points,
                    SWING_AXIS_RGB,
                    shaft_radius=0.004 * size_m,
                    head_radius=0.01 * size_m,
                    head_length=0.025 * size_m,
                )
            )
        # Foot frames with their corners and outline, the torso frame, the CoM.
        self.foot_nodes = []
        corner_r = max(CORNER_SPHERE_RADIUS_M, 0.006 * size_m)
        outline = sole_outline(cfg.corners_in_foot_m).astype(np.float32)
        for frame in cfg.foot_frames:
            node = scene.add_frame(
                f"/markers/{_node_name(frame)}",
                axes_length=0.06 * size_m,
                axes_radius=0.0025 * size_m,
            )
            self.foot_nodes.append(node)
            for c, corner in enumerate(cfg.corners_in_foot_m):
                scene.add_icosphere(
                    f"{node.name}/corner{c}",
                    radius=corner_r,
                    color=CORNER_RGB,
                    position=np.asarray(corner, dtype=float),
                    subdivisions=2,
                )
            scene.add_line_segments(
                f"{node.name}/outline", outline, SOLE_OUTLINE_RGB, thickness=0.0025 * size_m
            )
            scene.add_label(f"{node.name}/label", frame, position=(0.0, 0.0, 0.02 * size_m))
        self.torso_node = scene.add_frame(
            f"/markers/{_node_name(cfg.torso_frame)}",
            axes_length=0.12 * size_m,
            axes_radius=0.004 * size_m,
        )
        scene.add_label(
            f"{self.torso_node.name}/label",
            cfg.torso_frame,
            position=(0.0, 0.0, 0.12 * size_m),
            anchor="bottom-left",
        )
        self.com_node = scene.add_icosphere(
            "/markers/com", radius=0.02 * size_m, color=COM_RGB, subdivisions=2
        )
        scene.add_label(
            "/markers/com/label",
            "CoM",
            position=(0.0, 0.0, 0.025 * size_m),
            anchor="bottom-left",
        )
        self.com_ground_node = scene.add_cylinder(
            "/markers/com_ground", radius=0.025 * size_m, height=0.002, color=COM_RGB
        )
        self.floor = scene.add_grid(
            "/floor",
            width=3.0 * size_m,
            height=3.0 * size_m,
            cell_size=0.1,
            section_size=0.5,
            cell_color=FLOOR_CELL_RGB,
            section_color=FLOOR_SECTION_RGB,
        )

    def set_configuration(self, q: np.ndarray, floor_z_m: float = 0.0) -> Markers:
        """Move the robot and the markers to Pinocchio configuration ``q``."""
        xpos, xquat, markers = self.poser.pose(q)
        with self.server.atomic():
            for b, node in self.body_nodes.items():
                node.position = xpos[b]
                node.wxyz = xquat[b]
            for node, p, wxyz in zip(
                self.foot_nodes, markers.foot_position_m, markers.foot_wxyz, strict=True
            ):
                node.position = p
                node.wxyz = wxyz
            self.torso_node.position = markers.torso_position_m
            self.torso_node.wxyz = markers.torso_wxyz
            self.com_node.position = markers.com_m
            self.com_ground_node.position = (markers.com_m[0], markers.com_m[1], floor_z_m)
            self.floor.position = (0.0, 0.0, floor_z_m)
        return markers

    def set_opacity(self, opacity: float) -> None:
        for handle, alpha in self.geom_handles:
            handle.opacity = alpha * opacity

    def set_markers_visible(self, visible: bool) -> None:
        nodes = [*self.foot_nodes, self.torso_node, self.com_node, self.com_ground_node]
        for node in nodes + self.marker_handles:
            node.visible = visible

    def add_view_controls(self) -> None:
        """The panel's robot opacity slider and markers check box."""
        gui = self.server.gui
        opacity = gui.add_slider(
            "robot opacity", min=0.1, max=1.0, step=0.05, initial_value=ROBOT_OPACITY
        )
        opacity.on_update(lambda _: self.set_opacity(float(opacity.value)))
        markers = gui.add_checkbox("frames and markers", initial_value=True)
        markers.on_update(lambda _: self.set_markers_visible(bool(markers.value)))
        gui.add_markdown(LEGEND)

    def look_at(self, target_m: Sequence[float]) -> None:
        """Put the initial camera in front, to the robot's right, a little above, far enough
        to see the whole robot."""
        s = self.size_m
        x, y, z = (float(v) for v in target_m)
        self.server.initial_camera.position = (x + 0.75 * s, y - 0.9 * s, z + 0.15 * s)
        self.server.initial_camera.look_at = (x, y, z)


LEGEND = (
    "**Markers**: foot (sole) frames and the torso frame as axes (x red, y green, z blue); "
    "sole corners and outline red; CoM and its ground projection yellow; swing-joint axes "
    "magenta arrows."
)


def posture_order(names: Sequence[str]) -> list[str]:
    """Postures in the page's drop-down: standing, crouch, extended, then the others."""
    return [n for n in MAIN_POSTURES if n in names] + sorted(
        n for n in names if n not in MAIN_POSTURES
    )


# --------------------------------------------------------------------------- server
