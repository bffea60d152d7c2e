"""The elevation benchmark's pieces that need no episode: the oracle grid against the terrain, and the
report's counts."""

from __future__ import annotations

import numpy as np

from quadrupedgpt.bench.elevation import oracle_grid, report
from quadrupedgpt.terrain import get_terrain


def test_the_oracle_grid_is_the_terrain_at_cell_centres_and_bilinear_between() -> None:
    terrain = get_terrain("upward_stairs")
    grid = oracle_grid(terrain, cell_m=0.04)
    centres = (np.arange(-40, 40) + 0.5) * 0.04
    x, y = np.meshgrid(centres, centres[::7])
    np.testing.assert_allclose(grid(x, y), terrain.height_at(x, y), atol=1e-12)
    # halfway between two centres across the first riser (x = 0.50 .. 0.55 m): the mean of the two
    a, b = terrain.height_at(0.50, 0.02), terrain.height_at(0.54, 0.02)
    assert a < b and abs(grid(0.52, 0.02) - (a + b) / 2) < 1e-12


def test_the_report_counts_falls_per_arm() -> None:
    row = {"terrain": "flat", "truth_r_vxy": 90.0, "truth_fell": False, "truth_steps": 250,
           "oracle_r_vxy": 80.0, "oracle_fell": True, "oracle_steps": 30, "map_r_vxy": 70.0,
           "map_fell": True, "map_steps": 40, "rmse_m": 0.002, "p95_abs_m": 0.004,
           "observed_share": 0.6, "feet_observed_share": 0.9}
    text = report([{**row, "seed": 0}, {**row, "seed": 1, "map_fell": False, "map_r_vxy": 90.0}])
    assert "| flat | 2 | 90.0 | 0 | 80.0 | 2 | 80.0 | 1 |" in text
    assert "| flat | 0 | 90.0 | 80.0 (fell) | 70.0 (fell) | 40 |" in text
