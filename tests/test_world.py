"""World specs, layout, footprints and the MuJoCo build, checked against known geometry."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.world.build import World
from quadrupedgpt.world.footprint import Footprint
from quadrupedgpt.world.poses import free_spots, scripted_poses
from quadrupedgpt.world.scenarios import WORLDS, make_world
from quadrupedgpt.world.spec import ObjectSpec, PatchSpec, RoomSpec, WorldSpec


def _geom_corners(model: mujoco.MjModel, data: mujoco.MjData, g: int) -> np.ndarray:
    """World corners of geom g's local bounding box."""
    c, h = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    local = c + signs * h
    return data.geom_xpos[g] + local @ data.geom_xmat[g].reshape(3, 3).T


def test_footprint_rectangle_geometry() -> None:
    fp = Footprint.rectangle((1.0, 2.0), 2.0, 1.0, np.pi / 2, 0.5)
    assert fp.area_m2 == pytest.approx(2.0)
    np.testing.assert_allclose(fp.centroid_xy, [1.0, 2.0], atol=1e-12)
    # rotated by 90 degrees: the 2 m length now runs along y
    assert fp.contains(np.array([1.0, 2.9])) and not fp.contains(np.array([1.9, 2.0]))
    assert fp.distance(np.array([[1.0, 4.0], [1.0, 2.0]])) == pytest.approx([1.0, 0.0])
    mask = fp.rasterize((0.0, 0.0), 0.05, (100, 60))
    assert mask.sum() * 0.05 ** 2 == pytest.approx(2.0, rel=0.03)
    assert fp.max_extent_m == pytest.approx(np.hypot(2.0, 1.0))


def test_every_object_geom_lies_inside_its_footprint_and_reaches_its_edges() -> None:
    cats = ("table", "chair", "sofa", "bed", "clothes", "box", "plant", "cabinet", "ball")
    objs = tuple(ObjectSpec(c, (2.5 * i, 0.0), yaw=0.3 * i) for i, c in enumerate(cats))
    world = World(WorldSpec("all", objects=objs))
    model = world.build()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    table = world.label_table(model)
    for uid, inst in world.instances.items():
        if inst.category == "floor":
            continue
        geoms = np.flatnonzero(table.geom_uid == uid)
        assert len(geoms) == len(inst.parts) > 0
        corners = np.concatenate([_geom_corners(model, data, g) for g in geoms])
        if inst.category not in ("plant", "ball"):   # boxes: corners on or inside the rectangle
            assert np.all(inst.footprint.distance(corners[:, :2]) < 1e-6), inst.category
            # the rectangle's own corners are reached by some geom corner (within 2 cm)
            d = np.linalg.norm(inst.footprint.polygon[:, None] - corners[None, :, :2], axis=-1).min(1)
            assert np.all(d < 0.02), inst.category
        assert corners[:, 2].max() == pytest.approx(inst.footprint.height_m, abs=0.011), inst.category
        assert corners[:, 2].min() >= -1e-9


def test_labels_cover_every_world_geom_with_its_category() -> None:
    world = make_world("terrain_showcase")
    model = world.build()
    table = world.label_table(model)
    assert np.all(table.geom_uid > 0)
    for g in range(model.ngeom):
        cat = table.labels[int(table.geom_uid[g])][0]
        assert f"/{cat}/" in model.geom(g).name
    cats = {i.category for i in world.instances.values()}
    assert {"floor", "wall", "grass", "gravel", "mattress", "stairs", "slope", "bed", "clothes"} <= cats


def test_patch_physics_and_heights() -> None:
    world = make_world("terrain_showcase")
    model = world.build()
    by_cat = {i.category: u for u, i in world.instances.items()}
    table = world.label_table(model)

    def geoms(cat: str) -> np.ndarray:
        return np.flatnonzero(table.geom_uid == by_cat[cat])

    assert model.geom_solref[geoms("mattress")[0], 0] == pytest.approx(0.08)
    assert model.geom_friction[geoms("grass")[0], 0] == pytest.approx(0.5)
    assert model.geom_friction[geoms("floor")[0], 0] == pytest.approx(1.0)
    # stairs: 3 steps of 0.1 m; the top of the highest slab at 0.3 m
    st = geoms("stairs")
    tops = model.geom_pos[st, 2] + model.geom_size[st, 2]
    np.testing.assert_allclose(np.sort(tops), [0.1, 0.2, 0.3], atol=1e-9)
    assert world.instances[by_cat["slope"]].footprint.height_m == pytest.approx(0.302, abs=1e-6)


def test_generated_worlds_are_seeded_and_uncluttered() -> None:
    assert WORLDS["generated"](7) == WORLDS["generated"](7)
    assert WORLDS["generated"](7) != WORLDS["generated"](8)
    for seed in range(20):
        world = make_world("generated", seed)
        things = [i for i in world.instances.values() if i.category not in ("floor", "wall")]
        assert len([t for t in things if t.category not in ("grass", "gravel", "mattress", "floor")]) >= 3
        for a in things:   # no two instances touch
            for b in things:
                if a.uid < b.uid:
                    assert a.footprint.distance(b.footprint.polygon).min() > 0.1
        poses = scripted_poses(world, max_spots=4)
        assert len(poses) >= 8 and all(p.shape == (4, 4) for p in poses)


def test_scripted_spots_keep_clearance() -> None:
    world = make_world("bed_grass_clothes")
    spots = free_spots(world, spacing_m=1.0, clearance_m=0.5)
    assert len(spots) > 5
    for inst in world.instances.values():
        if inst.category in ("wall", "bed", "sofa", "table"):
            assert inst.footprint.distance(spots).min() >= 0.5


def _segment_hits(fp: Footprint, a: np.ndarray, b: np.ndarray) -> bool:
    t = np.linspace(0.0, 1.0, 400)[:, None]
    return bool(fp.contains(a + t * (b - a)).any())


def test_paper_scenarios_have_the_intended_layout() -> None:
    w = make_world("stairs_detour")
    start, goal = np.array(w.spec.markers["start"][:2]), np.array(w.spec.markers["goal"])
    stairs = next(i.footprint for i in w.instances.values() if i.category == "stairs")
    assert _segment_hits(stairs, start, goal)                         # the straight line climbs
    assert not _segment_hits(stairs, np.array([5.0, 0.0]), np.array([5.0, 1.35]))   # a flat passage
    w = make_world("frontier_wall")
    start, goal = np.array(w.spec.markers["start"][:2]), np.array(w.spec.markers["goal"])
    walls = [i.footprint for i in w.instances.values() if i.category == "wall"]
    assert any(_segment_hits(f, start, goal) for f in walls)          # the goal is hidden
    w = make_world("bed_grass_clothes")
    blue = [i for i in w.instances.values() if i.category == "clothes" and i.attributes["colour"] == "blue"]
    assert len(blue) == 1 and {"bed", "grass"} <= {i.category for i in w.instances.values()}


def test_bad_specs_raise_config_errors() -> None:
    with pytest.raises(ConfigError, match="unknown object category"):
        ObjectSpec("unicorn", (0.0, 0.0))
    with pytest.raises(ConfigError, match="unknown colour"):
        ObjectSpec("box", (0.0, 0.0), colour="octarine")
    with pytest.raises(ConfigError, match="patch kind"):
        PatchSpec("lava", (0.0, 0.0))
    with pytest.raises(ConfigError):
        RoomSpec((1.0, 1.0), (0.0, 2.0))
    with pytest.raises(ConfigError, match="unknown world"):
        make_world("atlantis")


def test_example_world_seeds_move_the_start_but_seed_0_is_the_nominal_one():
    from quadrupedgpt.world.scenarios import bed_grass_clothes

    assert bed_grass_clothes(0).markers["start"] == (1.0, 3.0, 0.0)
    starts = [bed_grass_clothes(s).markers["start"] for s in range(1, 11)]
    assert len(set(starts)) == 10 and starts == [bed_grass_clothes(s).markers["start"] for s in range(1, 11)]
    for x, y, yaw in starts:
        assert abs(x - 1.0) <= 0.2 and abs(y - 3.0) <= 0.2 and abs(yaw) <= 0.3
        assert all(isinstance(v, float) for v in (x, y, yaw))


def test_a_generated_room_starts_the_robot_on_free_floor_with_room_around_it():
    for seed in range(20):
        world = make_world("generated", seed)
        x, y, yaw = world.spec.markers["start"]
        assert -np.pi <= yaw <= np.pi
        xy = np.array([[x, y]])
        for inst in world.instances.values():
            if inst.category == "floor":
                continue
            # the standing Go2's footprint (a 0.45 m circle) clear of every wall, object and patch
            assert inst.footprint.distance(xy)[0] >= 0.45, (seed, inst.category)
