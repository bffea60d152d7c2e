"""Terrains against hand-computed geometry, and the MuJoCo model against the terrain's own heights."""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np
import pytest

from quadrupedgpt.errors import QuadrupedGPTError, TerrainError
from quadrupedgpt.terrain import (
    TERRAIN_NAMES,
    Flat,
    Slope,
    Stairs,
    Uneven,
    get_terrain,
    terrain_from_dict,
)


def _model(terrain) -> tuple[mujoco.MjModel, mujoco.MjData]:
    spec = mujoco.MjSpec()
    terrain.add_to_spec(spec)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def _ray_heights(model: mujoco.MjModel, data: mujoco.MjData, xy: np.ndarray) -> np.ndarray:
    geom = np.zeros(1, np.int32)
    down = np.array([0.0, 0.0, -1.0])
    top = 10.0
    dist = [mujoco.mj_ray(model, data, np.array([x, y, top]), down, None, 1, -1, geom) for x, y in xy]
    return top - np.array(dist)


def test_registry_has_the_paper_terrains_and_flat():
    assert TERRAIN_NAMES == (
        "flat",
        "uphill_slope",
        "downhill_slope",
        "upward_stairs",
        "downward_stairs",
        "uneven_ground",
    )
    for name in TERRAIN_NAMES:
        terrain = get_terrain(name)
        assert terrain.name == name
        assert terrain.edge_distance_m == 4.0
        assert terrain_from_dict(terrain.to_dict()) == terrain
        assert terrain_from_dict({"name": name}) == terrain


def test_slope_heights_at_known_points():
    # the benchmark slopes' nominal draws (a seed jitters the slope by +-0.03: tests/test_terrain_draws.py)
    up = replace(get_terrain("uphill_slope"), slope=-0.15)  # platform 0.6 m: a pit 0.15 * 3.7 m deep
    assert up.start_height == pytest.approx(-0.555)
    x = np.array([0.0, 0.2, 0.3, 1.0, 2.0, 2.025, 3.0, 4.0, 5.0, -2.0, 0.0, 1.0, 2.0])
    y = np.array([0.0, -0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -3.0, 3.0, 2.0])
    expected = -0.15 * (4.0 - np.maximum(np.maximum(np.abs(x), np.abs(y)), 0.3))
    expected = np.where(np.maximum(np.abs(x), np.abs(y)) > 4.0, 0.0, expected)
    np.testing.assert_allclose(up.height_at(x, y), expected, atol=1e-12)
    # Rise over run along the robot's path: +0.15 m per metre walked outwards (uphill).
    assert up.height_at(3.0, 0.0) - up.height_at(2.0, 0.0) == pytest.approx(0.15)
    down = replace(get_terrain("downhill_slope"), slope=0.4)  # platform 0.8 m: a peak 0.4 * 3.6 m high
    assert down.start_height == pytest.approx(1.44)
    assert down.height_at(1.0, 0.0) == pytest.approx(1.2)
    assert down.height_at(4.0, -2.0) == pytest.approx(0.0)
    assert down.height_at(3.0, 0.0) - down.height_at(2.0, 0.0) == pytest.approx(-0.4)


@pytest.mark.parametrize(("name", "height"), [("upward_stairs", -0.1), ("downward_stairs", 0.1)])
def test_benchmark_stairs_steps(name, height):
    # the nominal stairs (a seed jitters treads and risers: tests/test_terrain_draws.py)
    stairs = replace(get_terrain(name), tread_jitter_m=0.0, riser_jitter_m=0.0)
    # 8 m tile, 0.5 m treads, platform >= 0.8 (or 1.0) m: 7 whole treads, a 1.0 m platform.
    assert stairs.n_steps == 7
    assert stairs.platform_half_size_m == pytest.approx(0.5)
    assert stairs.start_height == pytest.approx(7 * height)
    tread_centres = 0.5 + 0.5 * np.arange(7) + 0.25  # 0.75 ... 3.75 m
    np.testing.assert_allclose(stairs.height_at(tread_centres, 0.0), height * (6 - np.arange(7)), atol=1e-12)
    # Square rings: the same tread height along -x, +y and off the axes.
    np.testing.assert_allclose(stairs.height_at(-2.25, 1.0), stairs.height_at(2.25, 0.0), atol=1e-12)
    np.testing.assert_allclose(stairs.height_at(0.3, 3.2), stairs.height_at(3.2, 0.0), atol=1e-12)
    grid = stairs.heights()
    row = grid.heights[grid.half_cells, grid.half_cells :]  # vertices along +x from the origin
    risers = np.flatnonzero(np.abs(np.diff(row)) > 1e-9)
    assert len(risers) == 7
    np.testing.assert_allclose(np.diff(row)[risers], -height)  # each riser one step towards the edge
    np.testing.assert_allclose(grid.x[grid.half_cells + risers], 0.5 + 0.5 * np.arange(7), atol=1e-9)
    np.testing.assert_allclose(np.diff(risers) * grid.resolution_m, 0.5)  # tread depth


def test_custom_stairs_and_platform_size():
    stairs = Stairs(step_width_m=0.3, step_height_m=0.05, platform_size_m=2.0)
    assert stairs.n_steps == 10  # floor((8 - 2) / 0.6)
    assert stairs.platform_half_size_m == pytest.approx(1.0)
    assert stairs.start_height == pytest.approx(0.5)
    assert stairs.height_at(1.1, 0.0) == pytest.approx(0.45)


@pytest.mark.parametrize("name", TERRAIN_NAMES)
def test_platform_is_flat(name):
    terrain = get_terrain(name)
    half = {"uphill_slope": 0.3, "downhill_slope": 0.4, "upward_stairs": 0.5, "downward_stairs": 0.5}
    if name not in half:
        terrain = Uneven(seed=3, platform_size_m=1.0) if name == "uneven_ground" else terrain
        half[name] = 0.5
    grid = terrain.heights()
    inside = np.maximum(np.abs(grid.x)[None, :], np.abs(grid.y)[:, None]) <= half[name] + 1e-9
    np.testing.assert_allclose(grid.heights[inside], terrain.start_height, atol=1e-12)


def test_uneven_ground_is_uniform_on_the_height_step_and_seeded():
    terrain = get_terrain("uneven_ground", seed=7)
    h = terrain.heights().heights
    assert h.min() >= 0.0 and h.max() <= 0.2 + 1e-12
    np.testing.assert_allclose(h / 0.005, np.rint(h / 0.005), atol=1e-9)
    # Every 4th vertex (0.2 m) is a random node: uniform over the 41 levels 0, 0.005, ..., 0.2.
    grid = terrain.heights()
    tile = np.abs(grid.x) <= 4.0 + 1e-9
    nodes = h[np.ix_(tile, tile)][::4, ::4]
    assert nodes.shape == (41, 41)
    assert nodes.mean() == pytest.approx(0.1, abs=0.006)
    assert nodes.min() == 0.0 and nodes.max() == pytest.approx(0.2)
    assert len(np.unique(np.rint(nodes / 0.005))) == 41
    np.testing.assert_array_equal(get_terrain("uneven_ground", seed=7).heights().heights, h)
    assert not np.array_equal(get_terrain("uneven_ground", seed=8).heights().heights, h)
    # The margin continues the tile's edge.
    y = np.linspace(-3.9, 3.9, 9)
    np.testing.assert_allclose(terrain.height_at(5.5, y), terrain.height_at(4.0, y), atol=1e-12)


@pytest.mark.parametrize("name", TERRAIN_NAMES)
def test_mujoco_rays_hit_height_at(name):
    terrain = get_terrain(name)
    model, data = _model(terrain)
    xy = np.random.default_rng(0).uniform(-5.95, 5.95, size=(400, 2))
    # height_at follows MuJoCo's triangulation (or the stairs' boxes), so it agrees even on risers and
    # ridges.
    np.testing.assert_allclose(
        _ray_heights(model, data, xy), terrain.height_at(xy[:, 0], xy[:, 1]), atol=1e-4
    )
    if isinstance(terrain, Stairs):     # 4 boxes per ring and the platform
        assert model.nhfield == 0 and model.ngeom == 4 * terrain.n_steps + 1
    elif name != "flat":
        assert model.nhfield == 1
        assert model.hfield_nrow[0] == model.hfield_ncol[0] == 241  # 12 m at 0.05 m
        np.testing.assert_allclose(model.hfield_size[0, :2], 6.0)


def test_ball_rests_on_the_collided_surface():
    terrain = get_terrain("upward_stairs")
    spec = mujoco.MjSpec()
    terrain.add_to_spec(spec)
    for i, (x, y) in enumerate([(2.25, 0.0), (0.0, 0.0), (5.0, -5.0)]):
        body = spec.worldbody.add_body(name=f"ball{i}", pos=[x, y, terrain.height_at(x, y) + 0.1])
        body.add_freejoint()
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.05, 0, 0], mass=1.0)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=400)
    for i, (x, y) in enumerate([(2.25, 0.0), (0.0, 0.0), (5.0, -5.0)]):
        xyz = data.body(f"ball{i}").xpos
        assert xyz[:2] == pytest.approx([x, y], abs=1e-3)
        assert xyz[2] == pytest.approx(terrain.height_at(x, y) + 0.05, abs=3e-3)


def test_height_at_broadcasts():
    terrain = get_terrain("downhill_slope")
    assert terrain.height_at(np.zeros((3, 1)), np.zeros(4)).shape == (3, 4)
    assert terrain.height_at(0.0, 0.0).shape == ()
    assert terrain.heights() is terrain.heights()  # built once
    with pytest.raises(ValueError):  # and shared read-only
        terrain.heights().heights[0, 0] = 1.0


def test_flat_is_a_plane_and_terrain_goes_in_a_scene_once():
    model, _ = _model(Flat())
    assert model.ngeom == 1 and model.geom_type[0] == mujoco.mjtGeom.mjGEOM_PLANE
    assert model.nlight == 2 and model.ntex == 2
    spec = mujoco.MjSpec()
    get_terrain("upward_stairs").add_to_spec(spec)
    with pytest.raises(TerrainError, match="only once"):
        get_terrain("flat").add_to_spec(spec)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: get_terrain("moon"), "allowed: flat, uphill_slope, downhill_slope"),
        (lambda: get_terrain(["flat"]), "unknown terrain"),
        (lambda: Slope(slope=float("nan")), "slope"),
        (lambda: Slope(slope=2.0), r"allowed: \[-1, 1\]"),
        (lambda: Slope(slope="0.2"), "must be a number"),
        (lambda: Slope(slope=0.1, platform_size_m=-1.0), "platform_size_m"),
        (lambda: Stairs(step_width_m=0.0, step_height_m=0.1), "step_width_m"),
        (lambda: Stairs(step_width_m=3.9, step_height_m=0.1, platform_size_m=1.0), "no whole tread"),
        (lambda: Stairs(step_width_m=0.5, step_height_m=0.9), "step_height_m"),
        (lambda: Uneven(min_height_m=0.2, max_height_m=0.1), "below min_height_m"),
        (lambda: Uneven(seed=-1), "seed"),
        (lambda: Uneven(seed=1.5), "seed"),
        (lambda: Flat(resolution_m=0.03), "whole number of cells"),
        (lambda: Flat(resolution_m=0.001, margin_m=10.0), "too many"),
        (lambda: terrain_from_dict({"kind": "lava"}), "allowed: flat, slope, stairs, uneven"),
        (lambda: terrain_from_dict({"kind": "slope"}), r"needs field\(s\) \['slope'\]"),
        (lambda: terrain_from_dict({"kind": "slope", "slope": 0.1, "steep": 1}), "unknown field"),
        (lambda: terrain_from_dict({"slope": 0.1}), "needs a 'kind'"),
        (lambda: terrain_from_dict([("kind", "flat")]), "dict"),
    ],
)
def test_bad_input_is_a_terrain_error(make, match):
    with pytest.raises(TerrainError, match=match) as info:
        make()
    assert isinstance(info.value, QuadrupedGPTError) and isinstance(info.value, ValueError)


def test_terrain_from_dict_builds_any_kind():
    slope = terrain_from_dict({"kind": "slope", "slope": 0.2})
    assert slope == Slope(0.2) and slope.start_height == pytest.approx(0.2 * 3.5)
    rough = terrain_from_dict({"kind": "uneven", "min_height_m": -0.05, "max_height_m": 0.05, "seed": 2})
    h = rough.heights().heights
    assert h.min() >= -0.05 and h.max() <= 0.05 and h.std() > 0.01
