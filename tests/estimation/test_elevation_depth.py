"""The head's depth camera and the map fused from it, against known geometry: the mount transform
against the simulator's camera, the noise statistics against the stereo model, a plane at a known
height from an analytic depth image, and a rendered step at the right cells."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np
import pytest

from quadrupedgpt.estimation.depth_points import near_segments
from quadrupedgpt.estimation.elevation import ElevationMap, ElevationMapConfig
from quadrupedgpt.estimation.elevation_mapper import ElevationMapper, ElevationMapperConfig
from quadrupedgpt.estimation.elevation_query import cell_of
from quadrupedgpt.perception.camera import DepthModel as PerceptionDepthModel
from quadrupedgpt.perception.frame import CameraIntrinsics as PerceptionIntrinsics
from quadrupedgpt.robot.camera_model import CameraIntrinsics, DepthModel
from quadrupedgpt.robot.depth_camera import (
    D435I_MAPPING,
    DepthCamera,
    DepthCameraConfig,
    add_depth_camera,
    mount_transform,
)
from quadrupedgpt.robot.go2 import HIP_OFFSETS, leg_ik, leg_points
from quadrupedgpt.robot.sim import SimGo2, build_model

STEP_X_M = 1.0       # the box's near face; its top is STEP_H_M above the floor
STEP_H_M = 0.1
BASE_Z_M = 0.30


def _step_scene(config: DepthCameraConfig) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """A floor, a 0.1 m box from x = 1 to 2 m, and a fixed body 'base' at (0, 0, 0.3) holding the camera."""
    spec = mujoco.MjSpec()
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1])
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.5, 1.0, STEP_H_M / 2],
                            pos=[STEP_X_M + 0.5, 0, STEP_H_M / 2])
    spec.worldbody.add_body(name="base", pos=[0, 0, BASE_Z_M])
    add_depth_camera(spec, config)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def test_types_moved_below_perception_keep_their_old_import_paths() -> None:
    assert PerceptionDepthModel is DepthModel and PerceptionIntrinsics is CameraIntrinsics


def test_the_mount_transform_composed_with_the_base_pose_is_the_simulators_camera() -> None:
    cfg = DepthCameraConfig()
    sim = SimGo2(build_model())
    sim.reset(yaw_rad=0.7)
    sim.data.qpos[3:7] = [0.98, 0.05, 0.17, 0.0]   # tilted as well
    sim.data.qpos[3:7] /= np.linalg.norm(sim.data.qpos[3:7])
    cam = DepthCamera(sim.model, cfg)
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, sim.data.qpos[3:7])
    T_base = np.eye(4)
    T_base[:3, :3], T_base[:3, 3] = R.reshape(3, 3), sim.data.qpos[:3]
    np.testing.assert_allclose(cam.pose(sim.data), T_base @ mount_transform(cfg), atol=1e-9)
    # optical axis 0.70 rad below the base's x axis, image right = base -y
    T = mount_transform(cfg)
    np.testing.assert_allclose(T[:3, 2], [np.cos(0.7), 0, -np.sin(0.7)])
    np.testing.assert_allclose(T[:3, 0], [0, -1, 0])
    assert sim.model.cam_fovy[cam.camera_id] == 58.0
    assert mujoco.mj_name2id(build_model(depth_camera=None), mujoco.mjtObj.mjOBJ_CAMERA, cfg.name) == -1


def test_depth_noise_range_and_holes_follow_the_stereo_model() -> None:
    cfg = DepthCameraConfig(width=80, height=60, pitch_down_rad=0.3)
    model, data = _step_scene(cfg)
    errors, sigmas, holes, plain = [], [], [], []
    with DepthCamera(model, cfg, seed=3) as cam:
        truth = cam.render_true(data)
        edge = cfg.depth.edges(truth)
        for _ in range(20):
            d = cam.render(data)
            ok = (d > 0) & (truth >= 0.25) & (truth <= 2.8)
            errors.append(d[ok] - truth[ok])
            sigmas.append(D435I_MAPPING.sigma_m(truth[ok]))
            inside = (truth >= 0.25) & (truth <= 2.8)
            holes.append(np.mean(d[inside & ~edge] == 0))
            plain.append(np.mean(d[inside & edge] == 0))
            assert np.all((d == 0) | ((d >= 0.2) & (d <= 3.0)))
    z = np.concatenate(errors) / np.concatenate(sigmas)
    assert np.mean(z) == pytest.approx(0.0, abs=0.03) and np.std(z) == pytest.approx(1.0, abs=0.03)
    assert np.mean(holes) == pytest.approx(0.02, abs=0.005)                # random dropout
    assert edge.sum() > 10 and np.mean(plain) == pytest.approx(1 - 0.98 * 0.3, abs=0.08)
    # the box's near top edge is where the holes are: the row above and below the jump in depth
    assert edge[:, cfg.width // 2].sum() >= 2


def test_seeded_depth_repeats() -> None:
    cfg = DepthCameraConfig()
    model, data = _step_scene(cfg)
    with DepthCamera(model, cfg, seed=11) as a, DepthCamera(model, cfg, seed=11) as b:
        np.testing.assert_array_equal(a.render(data), b.render(data))


def test_an_analytic_plane_is_mapped_at_its_height_within_the_noise() -> None:
    K = CameraIntrinsics.from_fov(64, 48, 58.0)
    T = np.eye(4)
    T[:3, :3] = mount_transform(DepthCameraConfig())[:3, :3]
    T[:3, 3] = (0.0, 0.0, 0.50)
    h = 0.12
    v, u = np.mgrid[0:48, 0:64]
    rays = np.stack([(u - K.cx) / K.fx, (v - K.cy) / K.fy, np.ones_like(u, float)], -1)
    rise = rays @ T[2, :3]                                   # world z per unit depth
    depth = (h - 0.50) / rise                                # every pixel looks down here
    model = DepthModel(min_m=0.2, max_m=3.0, noise=True)
    noisy = model.apply(depth, np.random.default_rng(0))
    m = ElevationMap(ElevationMapConfig(size_m=6.0, cell_m=0.04))
    counts = m.fuse_depth(noisy, K, T, 0.0, model)
    assert counts.points > 0.9 * 64 * 48 and m.frames_fused == 1
    sigma_far = model.sigma_m(3.0) * 0.25                    # height error at the far end, at most
    err = m.height[m.observed] - h
    assert np.all(err > -4 * sigma_far) and np.all(err < 4 * sigma_far)
    assert np.median(np.abs(err)) < 0.003


def test_a_rendered_step_is_mapped_at_the_right_cells() -> None:
    cfg = DepthCameraConfig(width=106, height=80)
    model, data = _step_scene(cfg)
    m = ElevationMap(ElevationMapConfig(cell_m=0.04))
    with DepthCamera(model, cfg, seed=0) as cam:
        for k in range(3):
            m.fuse_depth(cam.render(data), cfg.intrinsics, cam.pose(data), 0.1 * k, cfg.depth)
    xs, ys = m.cell_centers()
    X, Y = np.meshgrid(xs, ys)
    seen = m.observed & (np.abs(Y) < 0.3)
    floor = seen & (X > 0.5) & (X < STEP_X_M - 0.04)
    top = seen & (X > STEP_X_M + 0.04) & (X < STEP_X_M + 0.6)
    assert floor.sum() > 50 and top.sum() > 50
    np.testing.assert_allclose(m.height[floor], 0.0, atol=0.01)
    np.testing.assert_allclose(m.height[top], STEP_H_M, atol=0.015)
    # the step is where it is: along the centre line the filled map rises through half the step
    # within one cell of x = 1 m
    x = np.linspace(0.6, 1.5, 400)
    z = m.filled_height_at(x, 0.0)
    assert x[np.argmax(z > STEP_H_M / 2)] == pytest.approx(STEP_X_M, abs=0.04)


def test_leg_kinematics_match_the_model() -> None:
    sim = SimGo2(build_model(depth_camera=None))
    q = np.random.default_rng(1).uniform(sim.joint_ranges[:, 0], sim.joint_ranges[:, 1])
    sim.data.qpos[:7] = [0, 0, 0, 1, 0, 0, 0]
    sim.data.qpos[sim._qadr] = q
    mujoco.mj_kinematics(sim.model, sim.data)
    pts = leg_points(q)
    for i, leg in enumerate(("FL", "FR", "RL", "RR")):
        knee = sim.data.xpos[mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, f"{leg}_calf")]
        foot = sim.data.geom_xpos[sim.foot_geoms[i]]
        np.testing.assert_allclose(pts[i, 1], knee, atol=1e-9)
        np.testing.assert_allclose(pts[i, 2], foot, atol=2.5e-3)     # the foot's 2 mm x offset


def test_near_segments_by_hand() -> None:
    seg = np.array([[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]])
    pts = np.array([[0.5, 0.04, 0.0], [0.5, 0.0, 0.06], [1.04, 0.0, 0.0], [-0.03, 0.03, 0.0], [3, 3, 3]])
    np.testing.assert_array_equal(near_segments(pts, seg, 0.045), [True, False, True, True, False])


def test_the_legs_are_cut_out_of_the_frame() -> None:
    """A front foot held up in front of the camera is a bump in the map unless the joint angles are
    given to the mapper."""
    cfg = DepthCameraConfig(width=106, height=80)
    sim = SimGo2(build_model())
    sim.reset()
    q = sim.data.qpos[sim._qadr].copy()
    q[0:3] = leg_ik(0, np.array([0.50, 0.12, -0.20]) - HIP_OFFSETS[0])      # FL foot in the lower rows
    sim.data.qpos[sim._qadr] = q
    foot = leg_points(q)[0, 2] + sim.data.qpos[:3]
    base = np.eye(4)
    base[:3, 3] = sim.data.qpos[:3]
    tops = []
    with DepthCamera(sim.model, cfg, seed=0) as cam:
        depth = cam.render(sim.data)
        for joints in (None, q):
            mapper = ElevationMapper(ElevationMapperConfig(camera=cfg))
            mapper.add_depth(depth, base, 0.0, q=joints)
            x, y = np.meshgrid(foot[0] + np.linspace(-0.04, 0.04, 9), foot[1] + np.linspace(-0.04, 0.04, 9))
            tops.append(np.nanmax(np.append(mapper.map.height_at(x, y), -1.0)))
    assert tops[0] > foot[2] and tops[1] < 0.01


def test_the_mapper_starts_with_the_plane_through_the_feet() -> None:
    sim = SimGo2(build_model())
    sim.reset()
    state = sim.state()
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = state.base_rot, state.base_pos
    mapper = ElevationMapper()
    mapper.start(state.foot_pos, T, 0.0)
    feet = state.foot_pos
    ground = feet[:, 2] - 0.022
    np.testing.assert_allclose(mapper.ground(feet[:, 0], feet[:, 1]), ground, atol=1e-9)
    assert not mapper.observed_at(feet[:, 0], feet[:, 1]).any()           # assumed, not measured
    mapper.add_feet(feet, np.ones(4, bool), 0.0)                              # standing: measured
    assert mapper.observed_at(feet[:, 0], feet[:, 1]).all()
    # under the body and 0.45 m ahead: the feet's plane, assumed, not observed
    x, y = state.base_pos[0] + np.array([0.0, 0.45, -0.45]), state.base_pos[1] + np.array([0.0, 0.2, -0.25])
    np.testing.assert_allclose(mapper.ground(x, y), ground.mean(), atol=1e-6)
    assert not mapper.observed_at(x, y).any()


def test_the_assumed_start_area_follows_the_standing_feet() -> None:
    feet = np.array([[0.19, 0.14, 0.022], [0.19, -0.14, 0.022], [-0.19, 0.14, 0.022], [-0.19, -0.14, 0.022]])
    mapper = ElevationMapper()
    mapper.start(feet, np.eye(4), 0.0)
    assert mapper.ground(0.0, 0.0) == pytest.approx(0.0)
    lower = feet - [0.0, 0.0, 0.01]
    lower[:2, 2] -= 0.02                                          # front feet 3 cm down, rear 1 cm
    mapper.add_feet(lower, np.ones(4, bool), 0.1)
    counts = mapper.add_depth(np.zeros((48, 64)), np.eye(4), 0.1)
    assert counts.points == 0 and mapper.map.frames_empty == 1
    # the plane through the new contacts: -0.02 at x = 0, falling 0.02 / 0.38 m towards +x
    assert mapper.ground(0.0, 0.0) == pytest.approx(-0.02)
    assert mapper.ground(0.1, 0.05) == pytest.approx(-0.02 - 0.1 * 0.02 / 0.38)
    # the feet's own cells are measurements now: the prior (0 m, sigma 0.05 m, plus 1e-5 m^2 of process
    # noise over 0.1 s) fused with each foot (variance 1e-4 m^2)
    m = mapper.map
    r, c, _ = cell_of(lower[:, 0], lower[:, 1], m.origin_rc, m.config.cell_m, m.config.n_cells)
    k = (0.05 ** 2 + 1e-5) / (0.05 ** 2 + 1e-5 + 1e-4)
    np.testing.assert_allclose(m.height[r, c], k * (lower[:, 2] - 0.022), atol=1e-12)
    # a foot measures only where nothing was measured: standing 1 cm lower changes nothing there
    mapper.add_feet(lower - [0.0, 0.0, 0.01], np.ones(4, bool), 0.2)
    np.testing.assert_allclose(m.height[r, c], k * (lower[:, 2] - 0.022), atol=1e-12)
    assert not m.assumed[r, c].any()


def test_no_noisy_return_from_beyond_the_range() -> None:
    """The sky renders at the far plane (860 m on the terrains): its noise, sigma ~3 km, lands some
    pixels in range unless the true depth must be in range too."""
    sky = np.full((480, 640), 860.0)                 # about 1 pixel in 3,000 lands in 0.2-3 m
    old = DepthModel(min_m=0.2, max_m=3.0, noise=True).apply(sky, np.random.default_rng(0))
    assert np.count_nonzero(old) > 0
    assert np.count_nonzero(D435I_MAPPING.apply(sky, np.random.default_rng(0))) == 0
