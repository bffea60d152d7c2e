"""The instance map and memory on synthetic worlds with known geometry."""

import math

import numpy as np
import pytest
from scipy import ndimage

from quadrupedgpt.errors import PerceptionError
from quadrupedgpt.mapping.detections import Detection
from quadrupedgpt.mapping.fill import FillConfig, hull_cells
from quadrupedgpt.mapping.geometry import MapGeometry, Pose2D
from quadrupedgpt.mapping.gridworld import GridWorld, look_pose
from quadrupedgpt.mapping.instance_map import InstanceMap
from quadrupedgpt.mapping.mapper import Mapper, MapperConfig
from quadrupedgpt.mapping.memory import InstanceMemory, MemoryConfig, View
from quadrupedgpt.perception.frame import CameraIntrinsics

K = CameraIntrinsics.from_fov(160, 120, 58)


def _world() -> GridWorld:
    """10 m x 10 m, cells aligned with a map centred on the origin (map col = world col + 100)."""
    return GridWorld(200, 200, 0.05, (-5.0, -5.0))


def _map_cells(world: GridWorld, iid: int) -> np.ndarray:
    r, c = np.nonzero(world.footprint(iid))
    return (r + 100) * 400 + (c + 100)


def _observe(mapper, world, pose, cam_h=1.0, pitch=0.6):
    frame = world.render(K, look_pose(pose.x, pose.y, pose.yaw, cam_h, pitch))
    masks, attrs = world.masks(frame)
    return mapper.update(frame, masks, robot_pose=pose, attributes=attrs)


def test_one_object_seen_from_four_sides_is_one_instance():
    w = _world()
    box = w.add("box", 0.0, 0.0, 0.6, 0.4, 0.4, colour="red")
    m = Mapper.at_start(Pose2D(0, 0, 0))
    for ang in (0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi):
        cx, cy = 0.3 - 1.8 * math.cos(ang), 0.2 - 1.8 * math.sin(ang)
        _observe(m, w, Pose2D(cx, cy, ang))
    found = m.memory.find("box")
    assert len(m.memory) == 1 and len(found) == 1
    inst = found[0]
    assert len(inst.views) == 4 and inst.attribute("colour") == "red"
    truth = _map_cells(w, box)
    assert len(np.intersect1d(inst.cells, truth)) >= 0.9 * truth.size        # the top and sides are covered
    # the faces lie on cell borders, so a mapped cell may be the truth's neighbour, never further out
    grown = np.zeros(400 * 400, bool)
    grown[truth] = True
    grown = ndimage.binary_dilation(grown.reshape(400, 400), np.ones((3, 3), bool)).reshape(-1)
    assert grown[inst.cells].all()
    assert (m.map.channel("box").reshape(-1)[inst.cells] == inst.id).all()


def test_two_objects_of_one_category_one_metre_apart_stay_two():
    w = _world()
    a = w.add("chair", 1.5, -0.95, 1.95, -0.5, 0.5)
    b = w.add("chair", 1.5, 0.5, 1.95, 0.95, 0.5)   # 1 m gap between them, both in one mask
    m = Mapper.at_start(Pose2D(0, 0, 0))
    _observe(m, w, Pose2D(0, 0, 0))
    _observe(m, w, Pose2D(0.2, 0.1, -0.1))
    chairs = m.memory.find("chair")
    assert len(chairs) == 2
    truth = [np.argwhere(w.footprint(i)).mean(0) + 100 for i in (a, b)]
    got = [c.centroid_rc(400) for c in chairs]
    for g_, t in zip(sorted(got, key=lambda v: v[0]), sorted(truth, key=lambda v: v[0])):
        assert np.hypot(*(g_ - t)) * 0.05 <= 0.15  # front faces and tops seen: centroid near the truth


def test_attributes_are_queried_and_unknown_categories_give_nothing():
    w = _world()
    w.add("clothes", 1.5, -0.6, 1.9, -0.2, 0.05)
    w.add("clothes", 1.5, 0.4, 1.9, 0.8, 0.05)
    frame = w.render(K, look_pose(0, 0, 0, 1.0, 0.6))
    blue = np.isin(frame.seg_ids, [1])
    red = np.isin(frame.seg_ids, [2])
    m = Mapper.at_start(Pose2D(0, 0, 0))
    m.update(frame, [Detection("Clothes", blue, {"colour": "blue"}),
                     Detection("clothes", red, {"colour": "red"})])
    [inst] = m.memory.find("clothes", colour="blue")
    y = (inst.centroid_rc(400)[0] - 199.5) * 0.05
    assert y == pytest.approx(-0.4, abs=0.1)
    assert m.memory.find("sofa") == [] and m.memory.find("clothes", colour="green") == []


def test_map_is_the_papers_k_by_m_by_m_with_the_robot_at_the_centre_facing_east():
    w = GridWorld(400, 400, 0.05, (-10, -10))
    start = Pose2D(2.0, 1.0, math.pi / 2)                  # the robot starts facing world north
    w.add("plant", 1.8, 3.0, 2.2, 3.4, 0.9)                # 2 m ahead of it
    m = Mapper.at_start(start)
    _observe(m, w, start, cam_h=0.5, pitch=0.2)
    arr = m.map.as_array()
    assert arr.shape == (len(m.map.categories) + 3, 400, 400) and arr.dtype == np.int32
    assert arr[-2].sum() == 1 and arr[-2, 200, 200] == 1    # current position: the centre cell
    assert arr[-1, 200, 200] == 1 and arr[-3, 200, 200] == 1
    [plant] = m.memory.find("plant")
    r, c = plant.centroid_rc(400)
    assert abs(r - 199.5) < 3 and 2.0 <= (c - 199.5) * 0.05 <= 2.4   # east of the centre
    assert set(np.unique(arr[0])) == {0, plant.id}


def test_obstacle_heights_walls_and_tall_objects_but_not_floor_or_low_patches():
    w = _world()
    w.add_wall(2.0, -1.0, 2.1, 1.0, 2.0)
    w.add("grass", 0.8, -0.5, 1.6, 0.5, 0.0)
    w.add("mat", 0.8, 0.6, 1.6, 1.0, 0.1)
    m = Mapper.at_start(Pose2D(0, 0, 0))
    _observe(m, w, Pose2D(0, 0, 0), cam_h=0.5, pitch=0.3)
    obst = m.map.obstacles()
    assert obst[180:220, 240].sum() >= 30                # the wall face at x = 2.0 (col 240)
    assert not obst[195:205, 216:232].any()              # grass
    assert not obst[212:220, 216:232].any()              # 10 cm mat below the 15 cm band
    assert m.map.explored[190:210, 210:235].all() and not m.map.explored[200, 250]  # behind the wall


def test_memory_dilation_matches_within_p_and_merges_bridged_instances():
    imap = InstanceMap(MapGeometry(100, 0.05))
    mem = InstanceMemory(imap, MemoryConfig(dilation_cells=2))
    a = mem.add("box", np.array([50 * 100 + 10]), View((0, 0, 1, 1)))
    assert mem.add("box", np.array([50 * 100 + 12]), View((0, 0, 1, 1))).id == a.id   # 2 cells away
    b = mem.add("box", np.array([50 * 100 + 20]))                                      # 8 cells away
    assert b.id != a.id and len(mem) == 2
    assert mem.add("bin", np.array([50 * 100 + 20])).id not in (a.id, b.id)            # other category
    merged = mem.add("box", np.arange(50 * 100 + 13, 50 * 100 + 19), View((1, 1, 2, 2)))
    assert merged.id == a.id and len(mem.find("box")) == 1
    assert merged.cells.size == 9 and len(merged.views) == 3
    assert (imap.channel("box").reshape(-1)[merged.cells] == a.id).all()
    grown = mem.grow(a.id, np.arange(50 * 100 + 10, 50 * 100 + 22))    # a fill covering instance b
    assert len(mem.find("box")) == 1 and grown.cells.size == 12 and b.id not in mem.instances


def test_bad_mapper_input_is_a_clear_error_or_an_empty_update():
    w = _world()
    m = Mapper.at_start(Pose2D(0, 0, 0))
    frame = w.render(K, look_pose(0, 0, 0))
    with pytest.raises(PerceptionError, match="shape"):
        m.update(frame, {"box": np.ones((3, 3), bool)})
    with pytest.raises(PerceptionError, match="category"):
        m.update(frame, {"  ": np.ones((120, 160), bool)})
    with pytest.raises(PerceptionError, match="outside the map"):
        m.update(frame, robot_pose=Pose2D(50.0, 0.0, 0.0))
    assert m.frames == 0 and not m.map.explored.any()
    nan = type(frame)(frame.rgb, np.full_like(frame.depth, np.nan), K, frame.cam_to_world)
    u = m.update(nan, {"box": np.ones((120, 160), bool)})
    assert u.n_points == 0 and u.instance_ids == () and len(m.memory) == 0
    assert m.map.current[200, 200] and m.map.explored.sum() < 200   # only the robot's disc


def test_hull_fill_of_a_ring_is_the_square_and_degenerate_input_is_kept():
    M = 50
    ring = [r * M + c for r in range(10, 20) for c in range(10, 20) if r in (10, 19) or c in (10, 19)]
    square = [r * M + c for r in range(10, 20) for c in range(10, 20)]
    assert sorted(hull_cells(np.array(ring), M).tolist()) == square
    line = np.array([5 * M + c for c in range(3, 9)])
    assert (hull_cells(line, M) == line).all()


def test_solid_compact_objects_are_filled_but_flat_or_large_instances_are_not():
    w = _world()
    box = w.add("box", 0.0, 0.0, 0.8, 0.6, 0.7)          # taller than the camera: its inside is never seen
    w.add("grass", -3.0, -3.0, 1.0, -2.6, 0.0)           # an L-shaped flat patch
    w.add("grass", -3.0, -3.0, -2.6, 0.5, 0.0)
    truth = _map_cells(w, box)
    near = np.zeros(400 * 400, bool)
    near[truth] = True
    near = ndimage.binary_dilation(near.reshape(400, 400), np.ones((3, 3), bool)).reshape(-1)
    recall = {}
    for fill in (True, False):
        m = Mapper.at_start(Pose2D(0, 0, 0), config=MapperConfig(fill=FillConfig(enabled=fill)))
        for ang in np.arange(8) * math.pi / 4:
            pose = Pose2D(0.4 - 1.6 * math.cos(ang), 0.3 - 1.6 * math.sin(ang), ang)
            _observe(m, w, pose, cam_h=0.4, pitch=0.35)
        for pose in (Pose2D(-1.0, -1.0, -2.4), Pose2D(-1.0, -1.0, 3.1), Pose2D(-1.0, -1.0, -1.6)):
            _observe(m, w, pose, cam_h=0.4, pitch=0.4)
        [inst] = m.memory.find("box")
        recall[fill] = len(np.intersect1d(inst.cells, truth)) / truth.size
        assert near[inst.cells].all()                   # within a cell of the truth (faces on cell borders)
        grass = np.zeros(400 * 400, bool)
        for g in m.memory.find("grass"):
            grass[g.cells] = True
        r, c = np.divmod(np.flatnonzero(grass), 400)
        # the L's inner corner (x > -2.4 m, y > -2.4 m) stays empty: no hull over a flat patch
        assert grass.any() and not ((c > -2.4 / 0.05 + 200) & (r > -2.4 / 0.05 + 200)).any()
    assert recall[True] >= 0.95 and recall[False] < 0.7    # the ring of faces, filled


def test_labels_come_only_from_points_within_the_semantic_range():
    w = _world()
    w.add("box", 3.0, -0.3, 3.5, 0.3, 0.5)               # 3 m ahead of the camera
    for max_depth, expected in ((5.0, 1), (2.5, 0)):
        m = Mapper.at_start(Pose2D(0, 0, 0), config=MapperConfig(semantic_max_depth_m=max_depth))
        _observe(m, w, Pose2D(0, 0, 0), cam_h=0.5, pitch=0.1)
        assert len(m.memory.find("box")) == expected
        assert m.map.obstacles()[195:205, 258:262].any()     # the obstacle is mapped either way


def test_points_on_the_robot_itself_are_not_obstacles():
    w = _world()
    w.add("leg", 0.1, -0.05, 0.2, 0.05, 0.3)              # something 10-20 cm in front of the robot
    w.add("box", 1.0, -0.1, 1.2, 0.1, 0.3)
    m = Mapper.at_start(Pose2D(0, 0, 0))
    frame = w.render(K, look_pose(0.0, 0.0, 0.0, 0.4, 0.7))
    masks, _ = w.masks(frame)
    assert masks["leg"].any()                              # it is in view ...
    m.update(frame, masks, robot_pose=Pose2D(0, 0, 0))
    assert not m.map.obstacles()[195:205, 200:206].any() and not m.memory.find("leg")   # ... but dropped
    assert m.map.obstacles()[197:203, 220:224].any()


def test_a_fill_that_joins_another_touched_instance_skips_it():
    # regression: filling instance a to its hull swallowed instance b, which was filled next (KeyError)
    m = Mapper.at_start(Pose2D(0, 0, 0))
    M = 400
    ring = [(r, c) for r in range(100, 110) for c in range(100, 110) if r in (100, 109) or c in (100, 109)]
    ring = [rc for rc in ring if rc[1] != 109]            # a "C": open on one side
    a = m.memory.add("box", np.array([r * M + c for r, c in ring]))
    b = m.memory.add("box", np.array([105 * M + 105, 105 * M + 106, 104 * M + 105]))  # inside a's hull
    assert a.id != b.id and len(m.memory) == 2
    m.map.obstacle_voxels[100:110, 100:110] = 5          # both look solid
    m._fill([a.id, b.id])
    assert len(m.memory) == 1 and b.id not in m.memory.instances
    assert (m.map.channel("box")[105, 105]) == a.id
