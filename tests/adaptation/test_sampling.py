"""Grid and permutation counts against hand-computed numbers."""

import pytest

from quadrupedgpt.adaptation.errors import AdaptationError
from quadrupedgpt.adaptation.sampling import (
    candidate_grid,
    count_candidates,
    full_table_ranges,
    grid_axes,
    level_midpoints,
    quintile_points,
    with_centre,
)
from quadrupedgpt.behavior import PARAM_SPECS, Gait, Level
from quadrupedgpt.reasoning import RangeLocation

MEDIUM = {name: spec.level_range(Level.MEDIUM) for name, spec in PARAM_SPECS.items()}


def test_medium_axes_by_hand():
    axes = grid_axes(MEDIUM)
    assert axes["body_height_m"].tolist() == [0.20, 0.25, 0.30]
    assert axes["step_freq_hz"].tolist() == [2.5, 2.7, 2.9]
    assert axes["body_pitch_rad"].tolist() == [-0.08, 0.0, 0.08]
    assert axes["swing_height_m"].tolist() == [0.11, 0.13, 0.15]
    assert axes["stance_width_m"].tolist() == [0.21, 0.26]
    assert count_candidates(MEDIUM) == 3 * 3 * 3 * 3 * 2 == 162


def test_candidates_are_all_permutations_with_the_gait():
    cands = candidate_grid(MEDIUM, "bound")
    assert len(cands) == 162
    assert len({tuple(c.to_dict().values()) for c in cands}) == 162
    assert all(c.gait is Gait.BOUND for c in cands)
    # first parameter varies slowest, last fastest
    assert cands[0].body_height_m == 0.20 and cands[-1].body_height_m == 0.30
    assert cands[0].stance_width_m == 0.21 and cands[1].stance_width_m == 0.26


def test_levels_of_other_sizes():
    # very low height 0.10-0.15 -> 2 values; very high swing 0.21-0.25 -> 0.21, 0.23, 0.25
    ranges = dict(MEDIUM, body_height_m=(0.10, 0.15), swing_height_m=(0.21, 0.25))
    assert count_candidates(ranges) == 2 * 3 * 3 * 3 * 2 == 108


def test_full_table_grid_count():
    # height 0.10..0.45 (8), freq 1.5..3.9 (13), pitch -0.40..0.40 (11), swing 0.03..0.25 (12), width 0.05..0.45 (9)
    assert count_candidates(full_table_ranges()) == 8 * 13 * 11 * 12 * 9 == 123552


def test_fallback_widens_one_axis():
    loc = RangeLocation(levels={n: Level.MEDIUM for n in PARAM_SPECS}, fallback={"stance_width_m": "missing"})
    assert count_candidates(loc.ranges("full")) == 3 * 3 * 3 * 3 * 9
    assert count_candidates(loc.ranges("medium")) == 162


def test_ablation_points():
    assert level_midpoints("body_height_m") == [0.125, 0.175, 0.25, 0.35, 0.425]
    assert quintile_points(0.2, 0.3) == [0.2, 0.225, 0.25, 0.275, 0.3]


def test_missing_range_is_an_error():
    with pytest.raises(AdaptationError, match="stance_width_m"):
        grid_axes({k: v for k, v in MEDIUM.items() if k != "stance_width_m"})


def test_the_centre_of_the_ranges_joins_the_grid_once():
    cands = candidate_grid(MEDIUM, "trot")
    both = with_centre(cands, MEDIUM, "trot")
    assert len(both) == 163 and both[:162] == cands
    # medium levels: height 0.20-0.30, frequency 2.5-3.0, pitch -0.08-0.08, swing 0.11-0.16, width 0.21-0.29
    c = both[-1]
    assert (c.body_height_m, c.step_freq_hz, c.body_pitch_rad, c.swing_height_m, c.stance_width_m) == \
        pytest.approx((0.25, 2.75, 0.0, 0.135, 0.25))
    assert c not in cands and c.gait is Gait.TROT
    # ranges whose centres lie on the grid add nothing
    on_grid = {"body_height_m": (0.2, 0.3), "step_freq_hz": (2.5, 2.9), "body_pitch_rad": (-0.08, 0.08),
               "swing_height_m": (0.11, 0.15), "stance_width_m": (0.21, 0.31)}
    grid = candidate_grid(on_grid, "trot")
    assert with_centre(grid, on_grid, "trot") == grid
