"""Mapping-benchmark metrics against hand-computed ground truth, and one tiny end-to-end run."""

from __future__ import annotations

import argparse
import json
from types import SimpleNamespace

import numpy as np
import pytest

from quadrupedgpt.bench import mapping as bench
from quadrupedgpt.bench.mapping_metrics import covered_cells, hull_cells, score_world
from quadrupedgpt.mapping.geometry import MapGeometry, Pose2D
from quadrupedgpt.world.build import World
from quadrupedgpt.world.footprint import Footprint
from quadrupedgpt.world.poses import orbit_views
from quadrupedgpt.world.scenarios import make_world
from quadrupedgpt.world.spec import ObjectSpec, WorldSpec

GEOM = MapGeometry(40, 0.05, Pose2D(0.0, 0.0, 0.0))   # cells span [-1, 1) m; cell edges at multiples of 5 cm


def test_covered_cells_of_aligned_and_shifted_rectangles() -> None:
    centres = GEOM.cell_centres()
    aligned = Footprint.rectangle((0.1, 0.0), 0.4, 0.2, 0.0, 1.0)   # x in [-0.1, 0.3], y in [-0.1, 0.1]
    assert covered_cells(aligned.polygon, GEOM, centres).size == 8 * 4
    shifted = Footprint.rectangle((0.1125, 0.0125), 0.4, 0.2, 0.0, 1.0)   # a quarter cell off: one more row, column
    assert covered_cells(shifted.polygon, GEOM, centres).size == 9 * 5
    turned = MapGeometry(40, 0.05, Pose2D(0.0, 0.0, np.pi / 2))       # the map frame turned by 90 degrees
    assert covered_cells(aligned.polygon, turned, turned.cell_centres()).size == 8 * 4


def test_hull_cells_fill_a_u_shaped_outline() -> None:
    M = 40
    u_shape = np.zeros((M, M), bool)
    u_shape[10:20, 10:20] = True
    u_shape[12:20, 12:18] = False                # three sides of a 10 x 10 square seen, the top open
    filled = hull_cells(np.flatnonzero(u_shape), M)
    assert filled.size == 100 and set(np.flatnonzero(u_shape)) <= set(filled)
    line = np.array([5 * M + 3, 5 * M + 4, 5 * M + 5])
    np.testing.assert_array_equal(hull_cells(line, M), line)   # collinear: unchanged


def test_score_world_counts_exact_split_and_spurious() -> None:
    world = World(WorldSpec("two", objects=(ObjectSpec("box", (0.3, 0.3), size=(0.4, 0.4, 0.4)),
                                            ObjectSpec("box", (-0.5, -0.5), size=(0.3, 0.3, 0.3)))))
    a, b = (u for u, i in world.instances.items() if i.category == "box")
    centres = GEOM.cell_centres()
    gt_a = covered_cells(world.instances[a].footprint.polygon, GEOM, centres)
    gt_b = covered_cells(world.instances[b].footprint.polygon, GEOM, centres)
    inst = lambda i, c, cells: SimpleNamespace(id=i, category=c, cells=np.asarray(cells))
    memory = {1: inst(1, "box", gt_a), 2: inst(2, "box", gt_b[: gt_b.size // 2]), 3: inst(3, "box", gt_b[gt_b.size // 2:]),
              4: inst(4, "box", [0]), 5: inst(5, "chair", gt_a)}
    scores, spurious = score_world(world, GEOM, memory, {a, b}, centres)
    by_uid = {s.uid: s for s in scores}
    assert by_uid[a].iou == pytest.approx(1.0) and by_uid[a].exact and by_uid[a].centroid_err_m < 1e-9
    assert by_uid[b].n_pred == 2 and not by_uid[b].exact and by_uid[b].iou == pytest.approx(1.0)
    assert spurious == 2                          # the far-away box cell and the chair
    assert by_uid[a].gt_cells == 64 and by_uid[a].kind == "object"


def test_orbit_views_face_their_object_with_clearance() -> None:
    world = make_world("bed_grass_clothes")
    views = orbit_views(world)
    assert len(views) > 20
    obstacles = [i.footprint for i in world.instances.values() if i.category in ("wall", "sofa", "bed", "table")]
    for x, y, yaw in views:
        assert all(f.distance(np.array([x, y])) >= 0.4 - 1e-9 for f in obstacles)
        heading = np.array([np.cos(yaw), np.sin(yaw)])
        offsets = [i.footprint.centroid_xy - [x, y] for i in world.instances.values()
                   if i.category not in ("floor", "wall", "grass")]
        dists = [abs(heading[0] * d[1] - heading[1] * d[0]) for d in offsets]
        assert min(dists) < 1e-6                  # the optical axis passes through some object's centre


def test_tiny_benchmark_run_writes_its_report(tmp_path) -> None:
    p = argparse.ArgumentParser()
    bench.add_arguments(p)
    args = p.parse_args(["--worlds", "1", "--max-spots", "1", "--width", "80", "--height", "60", "--no-orbit",
                         "--out-dir", str(tmp_path), "--json", str(tmp_path / "m.json")])
    code = bench.run(args)
    data = json.loads((tmp_path / "m.json").read_text())
    assert code in (0, 1) and code == (0 if data["pass"] else 1)
    assert data["frames"] == 8 and "| check | result |" in (tmp_path / "mapping.md").read_text()
    assert {c["outcome"] for c in data["bad_input"]} <= {"error", "handled"}
    assert all(0.0 <= r["iou"] <= 1.0 for r in data["instances"])
