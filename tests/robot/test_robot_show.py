"""``armswing robot show`` and ``armswing replay --web``: the robot in the browser (viser).

The two screenshot tests run the real commands: a viser server, the page in headless
Chromium (the system's, through Playwright), a PNG once the scene is drawn; the PNG must
show the robot (its purple pixels), not only the page's panel and floor. The other tests
check the scene's content without a browser: which geoms are drawn, where the markers
are, the sole outline, the replay's frame lookup and the options' errors.
"""

from __future__ import annotations

import contextlib
import io
import socket
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from PIL import Image

from armswing import cli
from armswing.robot.mujoco_model import build_mujoco_model
from armswing.robot.robot import Robot
from armswing.viewer.scene import RobotPoser, posture_order, robot_shapes, sole_outline
from armswing.viewer.show import frame_index
from replay_runs import SHORT_JUMP, purple_replay_run

pytestmark = pytest.mark.xdist_group("robot_show")  # one Chromium at a time

#: The scene area of a screenshot: left of viser's panel (at x >= 945 px of 1280).
SCENE_WIDTH_PX = 900
#: Pixels of the robot (purple, translucent over white) a drawn scene has at least;
#: a page without the robot has none.
MIN_ROBOT_PIXELS = 3000
#: Distinct colours in the scene area at least (a blank canvas has one).
MIN_SCENE_COLOURS = 300


def call_cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return code, out.getvalue(), err.getvalue()


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def robot_pixels(png: Path) -> tuple[int, int]:
    """(robot pixels, distinct colours) in the scene area of a screenshot: robot pixels
    are purple, red and blue both well above green (the UI's blue has red below green,
    the floor grid is grey)."""
    rgb = np.asarray(Image.open(png).convert("RGB"), dtype=int)[:, :SCENE_WIDTH_PX]
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    purple = (b - g > 25) & (r - g > 10)
    colours = len(np.unique(rgb.reshape(-1, 3), axis=0))
    return int(purple.sum()), colours


# ------------------------------------------------------------------ screenshots
def test_robot_show_screenshot_draws_the_robot(tmp_path: Path) -> None:
    png = tmp_path / "purple.png"
    code, out, err = call_cli(
        ["robot", "show", "purple", "--screenshot", str(png), "--port", str(free_port())]
    )
    assert code == 0, err
    assert out.strip() == f"screenshot: {png}"
    assert Image.open(png).size == (1280, 800)
    pixels, colours = robot_pixels(png)
    assert colours >= MIN_SCENE_COLOURS, colours
    assert pixels >= MIN_ROBOT_PIXELS, pixels


def test_replay_web_screenshot_draws_the_run(tmp_path: Path, purple: Robot) -> None:
    run_dir = purple_replay_run(tmp_path / "run", purple)
    png = tmp_path / "replay.png"
    takeoff_s = SHORT_JUMP.stand_s + SHORT_JUMP.crouch_s + SHORT_JUMP.stance_s
    argv = ["replay", str(run_dir), "--web", "--screenshot", str(png)]
    code, out, err = call_cli([*argv, "--port", str(free_port()), "--at", str(takeoff_s + 0.1)])
    assert code == 0, err
    assert out.strip() == f"screenshot: {png}"
    pixels, colours = robot_pixels(png)
    assert colours >= MIN_SCENE_COLOURS, colours
    assert pixels >= MIN_ROBOT_PIXELS, pixels


# ------------------------------------------------------------- scene, no browser
def test_shapes_are_the_robot_geoms(purple: Robot, minibiped: Robot) -> None:
    model, _ = build_mujoco_model(purple, floor=True)
    shapes = robot_shapes(model)
    # Purple: boxes only; no floor plane, no contact spheres (drawn as corner markers).
    names = [model.geom(s.geom_id).name for s in shapes]
    assert all(not n.startswith("armswing_contact_") and n != "floor" for n in names)
    assert {s.kind for s in shapes} == {"box"}
    assert len(shapes) == model.ngeom - 1 - 8
    torso = next(s for s in shapes if model.body(s.body_id).name == "torso")
    np.testing.assert_allclose(torso.size, 2.0 * model.geom_size[torso.geom_id])
    # minibiped: capsules become closed triangle meshes of the capsule's extent.
    model_m, _ = build_mujoco_model(minibiped, floor=False)
    capsules = [s for s in robot_shapes(model_m) if s.kind == "mesh"]
    assert len(capsules) == 6
    for s in capsules:
        radius, half = model_m.geom_size[s.geom_id][:2]
        np.testing.assert_allclose(s.vertices[:, 2].max(), half + radius, rtol=1e-3)
        assert s.faces.shape[1] == 3 and s.faces.max() < len(s.vertices)


def test_mesh_geoms_keep_their_vertices(tmp_path: Path) -> None:
    box = tmp_path / "box.obj"
    verts = [(x, y, z) for x in (-0.1, 0.1) for y in (-0.05, 0.05) for z in (-0.02, 0.02)]
    faces = [
        (1, 2, 4), (1, 4, 3), (5, 7, 8), (5, 8, 6), (1, 5, 6), (1, 6, 2),
        (3, 4, 8), (3, 8, 7), (1, 3, 7), (1, 7, 5), (2, 6, 8), (2, 8, 4),
    ]  # fmt: skip
    lines = [f"v {x} {y} {z}" for x, y, z in verts] + [f"f {a} {b} {c}" for a, b, c in faces]
    box.write_text("\n".join(lines) + "\n")
    xml = tmp_path / "m.xml"
    xml.write_text(
        f'<mujoco><asset><mesh name="box" file="{box}"/></asset><worldbody><body>'
        '<freejoint/><geom type="mesh" mesh="box" rgba="0 1 0 0.5"/></body></worldbody></mujoco>'
    )
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(xml))
    (shape,) = robot_shapes(model)
    assert shape.kind == "mesh" and shape.faces.shape == (12, 3)
    extent = shape.vertices.max(axis=0) - shape.vertices.min(axis=0)
    np.testing.assert_allclose(np.sort(extent), [0.04, 0.1, 0.2], atol=1e-6)
    assert shape.rgb == (0, 255, 0) and shape.alpha == 0.5


@pytest.mark.parametrize("posture", ["standing", "crouch", "extended"])
def test_markers_are_the_configs_frames_and_com(purple: Robot, posture: str) -> None:
    model, imap = build_mujoco_model(purple, floor=False)
    q = purple.posture(posture)
    _, _, markers = RobotPoser(purple, model, imap).pose(q)
    data = purple.model.createData()
    pin.framesForwardKinematics(purple.model, data, q)
    np.testing.assert_allclose(markers.com_m, pin.centerOfMass(purple.model, data, q))
    # Soles flat on the floor: every corner at z = 0, the lowest one exactly.
    np.testing.assert_allclose(markers.corners_m[..., 2], 0.0, atol=1e-9)
    np.testing.assert_allclose(markers.foot_wxyz, [[1.0, 0.0, 0.0, 0.0]] * 2, atol=1e-9)
    torso = data.oMf[purple.torso_frame_id]
    np.testing.assert_allclose(markers.torso_position_m, torso.translation)
    # Purple's shoulders turn about the y axis, at the shoulders (above the CoM).
    np.testing.assert_allclose(np.abs(markers.swing_axis), [[0.0, 1.0, 0.0]] * 2, atol=1e-9)
    assert np.all(markers.swing_anchor_m[:, 2] > markers.com_m[2])


def test_sole_outline_goes_around_the_corners() -> None:
    corners = np.array([[0.1, 0.05, 0.0], [0.1, -0.05, 0.0], [-0.1, 0.05, 0.0], [-0.1, -0.05, 0.0]])
    segments = sole_outline(corners)
    lengths = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
    np.testing.assert_allclose(np.sort(lengths), [0.1, 0.1, 0.2, 0.2])  # no diagonal
    np.testing.assert_array_equal(segments[1:, 0], segments[:-1, 1])  # a closed ring
    np.testing.assert_array_equal(segments[0, 0], segments[-1, 1])


def test_frame_index_and_posture_order() -> None:
    times = np.array([0.0, 0.1, 0.2])
    assert [frame_index(times, t) for t in (-1.0, 0.0, 0.05, 0.1, 0.19, 0.2, 5.0)] == [
        0, 0, 0, 1, 1, 2, 2,
    ]  # fmt: skip
    assert posture_order(["z", "extended", "crouch", "a", "standing"]) == [
        "standing", "crouch", "extended", "a", "z",
    ]  # fmt: skip


# ------------------------------------------------------------------ bad input
def test_screenshot_needs_web(tmp_path: Path, purple: Robot) -> None:
    run_dir = purple_replay_run(tmp_path / "run", purple)
    code, _, err = call_cli(["replay", str(run_dir), "--screenshot", str(tmp_path / "x.png")])
    assert code == 2
    assert err.splitlines() == ["armswing: error: --screenshot needs --web"]


def test_unknown_posture_and_bad_port_are_one_line() -> None:
    code, _, err = call_cli(["robot", "show", "purple", "--posture", "squat"])
    assert code == 2 and len(err.splitlines()) == 1
    assert "no posture 'squat'" in err and "'standing'" in err
    code, _, err = call_cli(["robot", "show", "purple", "--port", "70000"])
    assert code == 2
    assert err.splitlines() == ["armswing: error: --port must be in 0..65535, got 70000"]


def test_missing_playwright_is_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import builtins

    real_import = builtins.__import__

    def no_playwright(name: str, *args: object, **kwargs: object) -> object:
        if name.startswith("playwright"):
            raise ImportError(name)
        return real_import(name, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(builtins, "__import__", no_playwright)
    png = tmp_path / "x.png"
    code, _, err = call_cli(["robot", "show", "minibiped", "--screenshot", str(png), "--port", "0"])
    assert code == 2
    assert err.splitlines() == [
        "armswing: error: --screenshot needs Playwright: pip install playwright"
    ]
    assert not png.exists()
