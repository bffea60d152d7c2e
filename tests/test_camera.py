"""The offscreen camera against known geometry: depth of a wall at a known distance, projection of a
known point, segmentation against the labels, the depth model, and bad input."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np
import pytest

from quadrupedgpt.errors import ConfigError, PerceptionError
from quadrupedgpt.perception.camera import Camera, DepthModel, require_depth
from quadrupedgpt.perception.camera_pose import look_at, pose_from_yaw_pitch
from quadrupedgpt.perception.frame import RGBDFrame
from quadrupedgpt.world.build import World
from quadrupedgpt.world.spec import ObjectSpec, WorldSpec

W, H = 64, 48


@pytest.fixture(scope="module")
def wall_world() -> tuple[World, mujoco.MjModel]:
    """A 3 m tall, 6 m wide box whose near face is at x = 2.75, and a 0.1 m red ball at (1.5, 0.4)."""
    world = World(WorldSpec("wall", objects=(
        ObjectSpec("box", (3.0, 0.0), size=(0.5, 6.0, 3.0), colour="white"),
        ObjectSpec("ball", (1.5, 0.4), size=(0.1, 0.1, 0.1), colour="red"))))
    return world, world.build()


def test_depth_of_a_wall_is_its_distance_along_the_optical_axis(wall_world) -> None:
    world, model = wall_world
    with Camera(model, world.label_table(model), width=W, height=H) as cam:
        frame = cam.render(cam_to_world=pose_from_yaw_pitch((0.0, 0.0, 1.0), 0.0, 0.0))
    assert frame.rgb.shape == (H, W, 3) and frame.depth.dtype == np.float32
    wall = frame.seg_ids == next(u for u, l in frame.labels.items() if l[0] == "box")
    assert wall.sum() > 0.5 * W * H
    # z-depth, not ray length: the same 2.75 m at the centre and at the image corners
    np.testing.assert_allclose(frame.depth[wall], 2.75, atol=2e-3)
    assert wall[0, 0] and wall[0, -1]


def test_intrinsics_project_a_known_point_to_its_pixel(wall_world) -> None:
    world, model = wall_world
    pose = look_at((0.0, -0.3, 0.6), (2.0, 0.2, 0.3))
    with Camera(model, world.label_table(model), width=W, height=H) as cam:
        frame = cam.render(cam_to_world=pose)
    ball_uid = next(u for u, l in world.labels.items() if l[0] == "ball")
    rows, cols = np.nonzero(frame.seg_ids == ball_uid)
    assert len(rows) > 3
    p_cam = np.linalg.inv(pose) @ np.array([1.5, 0.4, 0.05, 1.0])
    u, v, _ = frame.intrinsics.matrix @ (p_cam[:3] / p_cam[2])
    assert cols.mean() == pytest.approx(u, abs=0.5) and rows.mean() == pytest.approx(v, abs=0.5)
    # depth at the ball's pixels: its z in the camera frame minus at most its radius
    assert np.all(np.abs(frame.depth[rows, cols] - p_cam[2]) <= 0.06)
    assert frame.labels[ball_uid] == ("ball", ball_uid, {"colour": "red"})


def test_depth_range_and_seeded_noise(wall_world) -> None:
    world, model = wall_world
    sky = pose_from_yaw_pitch((0.0, 0.0, 1.0), np.pi, 0.0)   # looking away: only far floor and sky
    with Camera(model, None, width=W, height=H) as cam:
        frame = cam.render(cam_to_world=sky)
    assert frame.seg_ids is None and np.all(frame.depth[: H // 2] == 0.0)   # beyond 10 m: no return
    assert np.all((frame.depth == 0) | ((frame.depth >= 0.1) & (frame.depth <= 10.0)))
    noisy = DepthModel(noise=True)
    face = pose_from_yaw_pitch((0.0, 0.0, 1.0), 0.0, 0.0)
    frames = []
    for _ in range(2):
        with Camera(model, None, width=W, height=H, depth=noisy, seed=5) as cam:
            frames.append(cam.render(cam_to_world=face))
    np.testing.assert_array_equal(frames[0].depth, frames[1].depth)
    with Camera(model, world.label_table(model), width=W, height=H) as cam:
        truth = cam.render(cam_to_world=face)
    wall = truth.seg_ids == next(u for u, l in truth.labels.items() if l[0] == "box")
    err = frames[0].depth[wall] - truth.depth[wall]
    sigma = 2.75 ** 2 * 0.08 / (385.0 * 0.05)   # the D435i's own focal length, not the render's
    assert np.std(err) == pytest.approx(sigma, rel=0.15)


def test_named_camera_pose_is_read_from_the_model() -> None:
    spec = World(WorldSpec("empty")).to_spec(free_camera=False)
    spec.worldbody.add_camera(name="fixed", pos=[1.0, 2.0, 0.5], xyaxes=[0, -1, 0, 0, 0, 1], fovy=45.0)
    model = spec.compile()
    with Camera(model, camera="fixed", width=W, height=H) as cam:
        frame = cam.render()
    # MuJoCo x = (0, -1, 0), y = (0, 0, 1) so it looks along +x: optical right -y, down -z, forward +x
    np.testing.assert_allclose(frame.cam_to_world[:3, :3], [[0, 0, 1], [-1, 0, 0], [0, -1, 0]], atol=1e-9)
    np.testing.assert_allclose(frame.cam_to_world[:3, 3], [1.0, 2.0, 0.5])
    assert frame.intrinsics.fy == pytest.approx(0.5 * H / np.tan(np.deg2rad(22.5)))


def test_bad_input_gives_clear_errors(wall_world) -> None:
    world, model = wall_world
    with pytest.raises(ConfigError, match="no camera"):
        Camera(model, camera="nope")
    with pytest.raises(ConfigError, match="label table"):
        Camera(World(WorldSpec("empty")).build(), world.label_table(model))
    with pytest.raises(ConfigError, match="offscreen buffer"):
        Camera(model, width=5000, height=10)
    with pytest.raises(ConfigError):
        DepthModel(min_m=2.0, max_m=1.0)
    cam = Camera(model, width=W, height=H)
    with pytest.raises(ConfigError, match="finite"):
        cam.render(cam_to_world=np.full((4, 4), np.nan))
    cam.close()
    k = cam.intrinsics
    empty = RGBDFrame(np.zeros((H, W, 3), np.uint8), np.full((H, W), np.nan), k, np.eye(4))
    with pytest.raises(PerceptionError, match="no valid return"):
        require_depth(empty)
    mixed = np.ones((H, W), np.float32)
    mixed[0, 0], mixed[0, 1] = np.nan, -1.0
    d = require_depth(RGBDFrame(empty.rgb, mixed, k, np.eye(4)))
    assert d[0, 0] == 0 and d[0, 1] == 0 and d[1, 1] == 1


def test_preview_panel_puts_rgb_depth_and_segmentation_side_by_side(wall_world) -> None:
    from quadrupedgpt.perception.preview import frame_panel

    world, model = wall_world
    with Camera(model, world.label_table(model), width=W, height=H) as cam:
        frame = cam.render(cam_to_world=pose_from_yaw_pitch((0.0, 0.0, 1.0), np.pi, 0.0))
    panel = frame_panel(frame)
    assert panel.shape == (H, 3 * W, 3) and panel.dtype == np.uint8
    np.testing.assert_array_equal(panel[:, :W], frame.rgb)
    no_return = frame.depth == 0
    assert no_return.any() and np.all(panel[:, W:2 * W][no_return] == 0)
    assert np.all(panel[:, 2 * W:][frame.seg_ids == 0] == 0)


def test_go2_head_camera_sees_a_labelled_world() -> None:
    from quadrupedgpt.robot.sim import build_model
    from quadrupedgpt.world.scenarios import make_world

    world = make_world("bed_grass_clothes")
    model = build_model(add_scene=world.add_to_spec)   # the world added into the robot's spec
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    with Camera(model, world.label_table(model), camera="head_rgbd", width=W, height=H) as cam:
        frame = cam.render(data)
    forward = frame.cam_to_world[:3, 2]
    np.testing.assert_allclose(forward, [np.cos(np.deg2rad(15)), 0.0, -np.sin(np.deg2rad(15))], atol=1e-6)
    cats = {label[0] for label in frame.labels.values()}
    assert {"floor", "wall"} <= cats and np.all(frame.seg_ids >= 0)
    robot_geoms = [g for g in range(model.ngeom) if not model.geom(g).name.startswith("w")]
    assert robot_geoms and np.all(world.label_table(model).geom_uid[robot_geoms] == 0)


class _FlakyRenderer:
    """A stand-in for MuJoCo's renderer whose segmentation read-back fails ``fails`` times (MuJoCo's
    own renderer raised IndexError once in 44 agent episodes on a loaded machine)."""

    def __init__(self, fails: int) -> None:
        self.fails, self.calls, self.seg_on = fails, 0, False

    def enable_segmentation_rendering(self):
        self.seg_on = True

    def disable_segmentation_rendering(self):
        self.seg_on = False

    def update_scene(self, data, camera):
        pass

    def render(self):
        self.calls += 1
        if self.calls <= self.fails:
            raise IndexError("index 15820096 is out of bounds for axis 0 with size 61")
        return np.zeros((2, 2, 2), np.int32)


def test_a_bad_segmentation_read_back_is_rendered_again_then_a_render_error():
    from quadrupedgpt.perception.camera import Camera
    from quadrupedgpt.render import RenderError

    once = _FlakyRenderer(1)
    assert Camera._segmentation(once, None, 0).shape == (2, 2, 2) and once.calls == 2 and not once.seg_on
    always = _FlakyRenderer(5)
    with pytest.raises(RenderError, match="outside the scene"):
        Camera._segmentation(always, None, 0)
    assert always.calls == 2 and not always.seg_on
