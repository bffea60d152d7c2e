"""Jittered stairs, discrete boxes and the terrain families, against hand-computed geometry."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from quadrupedgpt.errors import TerrainError
from quadrupedgpt.terrain import Stairs, get_terrain, terrain_from_dict
from quadrupedgpt.terrain.boxes import Boxes
from quadrupedgpt.terrain.draws import (BOX_RANGE_M, FAMILIES, RISER_RANGE_M, SLOPE_RANGE, TREAD_RANGE_M,
                                        UNEVEN_RANGE_M, draw_terrain, draw_terrains)


def _ray(model, data, x, y, top=5.0):
    geom = np.zeros(1, np.int32)
    return top - mujoco.mj_ray(model, data, np.array([x, y, top]), np.array([0.0, 0, -1]), None, 1, -1, geom)


def _compiled(terrain):
    spec = mujoco.MjSpec()
    terrain.add_to_spec(spec)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def test_jittered_stairs_rings_follow_their_draw():
    s = Stairs(step_width_m=0.5, step_height_m=0.1, platform_size_m=1.0, tread_jitter_m=0.05,
               riser_jitter_m=0.02, seed=4)
    rng = np.random.default_rng(4)
    most = int(np.floor(7.0 / (2 * 0.45) + 1e-9)) + 1
    treads = 0.5 + rng.uniform(-0.05, 0.05, most)
    risers = 0.1 + rng.uniform(-0.02, 0.02, most)
    bounds = 4.0 - np.cumsum(treads)
    n = int(np.sum(bounds >= 0.5 - 1e-9))
    assert s.n_steps == n and s.platform_half_size_m == pytest.approx(bounds[n - 1])
    # mid-tread of ring k is at the sum of the k risers outside it
    for k in range(n):
        d_out = 4.0 if k == 0 else bounds[k - 1]
        mid = (d_out + bounds[k]) / 2
        assert s.height_at(mid, 0.0) == pytest.approx(risers[:k].sum())
        assert s.height_at(0.0, -mid) == pytest.approx(risers[:k].sum())     # square rings
    assert s.start_height == pytest.approx(risers[:n].sum())
    assert np.all(np.abs(np.diff(bounds[:n]) + 0.5) <= 0.05 + 1e-12)
    # the boxes' tops are where height_at says, and the risers are vertical
    model, data = _compiled(s)
    for x in np.linspace(0.0, 5.5, 23):
        assert _ray(model, data, x, 0.3) == pytest.approx(s.height_at(x, 0.3), abs=1e-6)
    edge = bounds[2]
    assert _ray(model, data, edge + 1e-4, 0.0) == pytest.approx(risers[:2].sum(), abs=1e-6)
    assert _ray(model, data, edge - 1e-4, 0.0) == pytest.approx(risers[:3].sum(), abs=1e-6)


def test_stairs_jitter_is_checked():
    with pytest.raises(TerrainError, match="tread_jitter_m"):
        Stairs(step_width_m=0.3, step_height_m=0.1, tread_jitter_m=0.2)
    with pytest.raises(TerrainError, match="riser_jitter_m"):
        Stairs(step_width_m=0.3, step_height_m=0.1, riser_jitter_m=0.2)
    with pytest.raises(TerrainError, match="seed"):
        Stairs(step_width_m=0.3, step_height_m=0.1, seed=-2)


def test_boxes_stand_on_the_ground_and_keep_the_platform_clear():
    b = Boxes(max_height_m=0.15, min_size_m=0.3, max_size_m=1.0, count=40, seed=2, platform_size_m=1.0)
    boxes = b.boxes
    assert 20 <= len(boxes) <= 40
    assert np.all((boxes[:, 4] >= 0.075) & (boxes[:, 4] <= 0.15))
    assert np.all(boxes[:, 1] - boxes[:, 0] <= 1.0 + 1e-12) and np.all(boxes[:, :4] >= -4) and np.all(boxes[:, :4] <= 4)
    outside = (boxes[:, 1] <= 0.5 + 1e-9) & (boxes[:, 0] >= -0.5 - 1e-9)
    clear = (boxes[:, 0] >= 0.5 - 1e-9) | (boxes[:, 1] <= -0.5 + 1e-9) | (boxes[:, 2] >= 0.5 - 1e-9) \
        | (boxes[:, 3] <= -0.5 + 1e-9)
    assert np.all(clear | ~outside) and np.all(clear)
    grid = np.linspace(-0.49, 0.49, 11)    # inside the platform (its edge may touch a box)
    assert np.all(b.height_at(grid[:, None], grid[None, :]) == 0.0)
    # the highest box wins where they overlap; rays see the same surface
    x0, x1, y0, y1, h = boxes[0]
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    under = (boxes[:, 0] <= cx) & (boxes[:, 1] >= cx) & (boxes[:, 2] <= cy) & (boxes[:, 3] >= cy)
    assert b.height_at(cx, cy) == pytest.approx(boxes[under, 4].max())
    model, data = _compiled(b)
    for x, y in np.random.default_rng(0).uniform(-4.5, 4.5, (60, 2)):
        assert _ray(model, data, x, y) == pytest.approx(b.height_at(x, y), abs=1e-6)
    assert terrain_from_dict(b.to_dict()) == b


def test_benchmark_seeds_draw_different_terrains_round_the_paper_values():
    stairs = [get_terrain("upward_stairs", seed=s) for s in range(5)]
    assert len({t.start_height for t in stairs}) == 5
    x = np.linspace(0.0, 4.0, 4001)
    for t in stairs:
        rise = np.diff(t.height_at(x, 0.0))                 # walking outwards: each riser one step up
        risers, where = rise[np.abs(rise) > 1e-9], x[1:][np.abs(rise) > 1e-9]
        assert len(risers) == t.n_steps and np.all((risers >= 0.085 - 1e-9) & (risers <= 0.115 + 1e-9))
        assert np.all(np.abs(np.diff(where) - 0.5) <= 0.04 + 2e-3)
    slopes = [get_terrain("downhill_slope", seed=s).slope for s in range(20)]
    assert min(slopes) >= 0.37 - 1e-9 and max(slopes) <= 0.43 + 1e-9 and np.std(slopes) > 0.01
    assert get_terrain("upward_stairs", seed=3) == get_terrain("upward_stairs", seed=3)


def test_families_span_the_ranges():
    terrains = draw_terrains(60)
    by = {f: [t for g, t in terrains if g == f] for f in FAMILIES}
    assert all(len(v) == 10 for v in by.values())
    for t in by["stairs_up"] + by["stairs_down"]:
        assert RISER_RANGE_M[0] <= abs(t.step_height_m) <= RISER_RANGE_M[1]
        assert TREAD_RANGE_M[0] <= t.step_width_m <= TREAD_RANGE_M[1]
    assert all(t.step_height_m < 0 for t in by["stairs_up"]) and all(t.step_height_m > 0 for t in by["stairs_down"])
    assert all(SLOPE_RANGE[0] <= abs(t.slope) <= SLOPE_RANGE[1] for t in by["slope_up"] + by["slope_down"])
    assert all(UNEVEN_RANGE_M[0] <= t.max_height_m <= UNEVEN_RANGE_M[1] for t in by["uneven"])
    assert all(BOX_RANGE_M[0] <= t.max_height_m <= BOX_RANGE_M[1] for t in by["boxes"])
    assert draw_terrain("boxes", 7) == draw_terrain("boxes", 7)
    with pytest.raises(TerrainError, match="allowed: stairs_up"):
        draw_terrain("lava", 0)
