"""Integration: a rendered MuJoCo world (the paper's stairs-detour scenario), the oracle segmenter,
the mapper and the navigator, from scripted camera poses to a safe and a fast path."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest

from quadrupedgpt.mapping.detections import Detection
from quadrupedgpt.mapping.geometry import Pose2D
from quadrupedgpt.mapping.mapper import Mapper
from quadrupedgpt.perception.camera import Camera
from quadrupedgpt.perception.oracle import OracleSegmenter
from quadrupedgpt.planning.navigator import NavGoal, Navigator, NavStatus
from quadrupedgpt.world.poses import STANDABLE, scripted_poses
from quadrupedgpt.world.scenarios import make_world


def _dense(path_xy: np.ndarray) -> np.ndarray:
    return np.vstack([a + np.outer(np.linspace(0, 1, 200, endpoint=False), b - a)
                      for a, b in zip(path_xy[:-1], path_xy[1:])] + [path_xy[-1:]])


@pytest.fixture(scope="module")
def mapped():
    world = make_world("stairs_detour")
    model = world.build()
    x, y, yaw = world.spec.markers["start"]
    mapper = Mapper.at_start(Pose2D(x, y, yaw))
    seg = OracleSegmenter()
    names = ["stairs", "ball", "box", "plant", "cabinet", "wall"]
    with Camera(model, world.label_table(model), width=160, height=120) as cam:
        for T in scripted_poses(world, spacing_m=2.5, n_yaw=6, height_m=0.5, pitch_down_deg=20):
            frame = cam.render(cam_to_world=T)
            mapper.update(frame, seg.segment(frame, names))
    return world, mapper, Pose2D(x, y, yaw)


def test_rendered_world_maps_the_ball_once_where_it_is(mapped):
    world, mapper, _ = mapped
    [ball] = mapper.memory.find("ball")
    [truth] = world.footprints("ball").values()
    xy = mapper.map.geometry.rc_to_world(ball.centroid_rc(mapper.map.geometry.size_cells))
    assert np.hypot(*(xy - truth.centroid_xy)) <= 0.1


def test_safe_costs_detour_round_the_stairs_and_hurry_costs_cross_them(mapped):
    world, mapper, start = mapped
    [stairs] = world.footprints("stairs").values()
    nav = Navigator(mapper.map, mapper.memory)
    nav.set_goal(NavGoal("ball"))
    safe = nav.step(start, {"stairs": 1.0, "wall": 1.0})
    fast = nav.step(start, {"stairs": 0.1, "wall": 1.0})
    assert safe.status is NavStatus.TO_GOAL and fast.status is NavStatus.TO_GOAL
    assert stairs.distance(_dense(safe.plan.path_xy)).min() >= 0.25     # robot radius 0.3, 5 cm cells
    assert stairs.contains(_dense(fast.plan.path_xy)).mean() > 0.2
    assert fast.plan.length_m < safe.plan.length_m - 0.5
    [ball] = world.footprints("ball").values()
    for step in (safe, fast):
        assert ball.distance(step.plan.path_xy[-1:])[0] <= 0.5           # ends within the success radius


def test_frontier_exploration_finds_the_ball_behind_the_wall_in_a_rendered_world():
    from quadrupedgpt.perception.camera_pose import pose_from_yaw_pitch

    world = make_world("frontier_wall")
    model = world.build()
    x, y, yaw = world.spec.markers["start"]
    pose = Pose2D(x, y, yaw)
    mapper = Mapper.at_start(pose)
    nav = Navigator(mapper.map, mapper.memory)
    nav.set_goal(NavGoal("ball", {"colour": "red"}))
    seg, names = OracleSegmenter(), ["ball", "chair", "sofa", "table", "wall"]
    costs = {"chair": 1.0, "sofa": 1.0, "table": 1.0, "wall": 1.0}
    [ball] = world.footprints("ball").values()
    statuses, visited = [], []
    with Camera(model, world.label_table(model), width=120, height=90) as cam:
        for _ in range(60):
            T = pose_from_yaw_pitch((pose.x, pose.y, 0.34), pose.yaw, np.deg2rad(15))
            frame = cam.render(cam_to_world=T)
            # one detection per visible instance, its attributes (colour) from the oracle's labels
            dets = [Detection(name, mask, frame.labels[uid][2])
                    for name, per_uid in seg.segment_instances(frame, names).items()
                    for uid, mask in per_uid.items()]
            mapper.update(frame, dets, robot_pose=pose)
            step = nav.step(pose, costs)
            statuses.append(step.status)
            if step.status is NavStatus.REACHED:
                break
            assert step.status in (NavStatus.EXPLORING, NavStatus.TO_GOAL), step.message
            nxt = step.plan.lookahead(pose.xy, 0.6)
            d = nxt - pose.xy
            pose = Pose2D(nxt[0], nxt[1], float(np.arctan2(d[1], d[0])) if np.hypot(*d) > 1e-9 else pose.yaw)
            visited.append(pose.xy)
    assert statuses[0] is NavStatus.EXPLORING and statuses[-1] is NavStatus.REACHED
    assert ball.distance(pose.xy[None])[0] <= 0.55
    for inst in world.instances.values():          # the robot kept clear of walls and furniture
        if inst.category not in STANDABLE:
            assert inst.footprint.distance(np.array(visited)).min() > 0.2, inst.category


def test_example_task_walks_through_the_bed_and_grass_to_the_blue_clothes():
    """The paper's example: "walk through the bed and grass, find the blue clothes"."""
    world = make_world("bed_grass_clothes")
    model = world.build()
    x, y, yaw = world.spec.markers["start"]
    start = Pose2D(x, y, yaw)
    mapper, seg = Mapper.at_start(start), OracleSegmenter()
    names = ["bed", "grass", "clothes", "sofa", "table", "chair", "plant", "cabinet", "wall"]
    with Camera(model, world.label_table(model), width=160, height=120) as cam:
        for T in scripted_poses(world, spacing_m=2.0, n_yaw=6, height_m=0.5, pitch_down_deg=20):
            frame = cam.render(cam_to_world=T)
            mapper.update(frame, [Detection(n, mask, frame.labels[uid][2])
                                  for n, per_uid in seg.segment_instances(frame, names).items()
                                  for uid, mask in per_uid.items()])
    assert {i.attribute("colour") for i in mapper.memory.find("clothes")} == {"blue", "red", "yellow"}
    nav = Navigator(mapper.map, mapper.memory)
    nav.set_goal(NavGoal("clothes", {"colour": "blue"}))
    furniture = {k: 1.0 for k in ("sofa", "table", "chair", "plant", "cabinet", "wall", "clothes")}
    usual = nav.step(start, {**furniture, "bed": 1.0, "grass": 0.5})
    through = nav.step(start, {**furniture, "bed": 0.0, "grass": 0.0})
    [bed] = world.footprints("bed").values()
    [grass] = world.footprints("grass").values()
    blue = next(i for i in world.instances.values() if i.category == "clothes"
                and i.attributes.get("colour") == "blue")
    for step in (usual, through):
        assert step.status is NavStatus.TO_GOAL
        assert blue.footprint.distance(step.plan.path_xy[-1:])[0] <= 0.5
    assert bed.distance(_dense(usual.plan.path_xy)).min() >= 0.25
    assert bed.contains(_dense(through.plan.path_xy)).mean() > 0.2
    assert grass.contains(_dense(through.plan.path_xy)).mean() > 0.2
