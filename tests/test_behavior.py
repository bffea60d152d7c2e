import math

import numpy as np
import pytest

from quadrupedgpt.behavior import PARAM_SPECS, BehaviorParams, Gait, Level
from quadrupedgpt.errors import ConfigError


def test_midpoint_is_middle_of_full_range():
    p = BehaviorParams.midpoint()
    assert p.body_height_m == pytest.approx(0.275)
    assert p.step_freq_hz == pytest.approx(2.75)
    assert p.body_pitch_rad == pytest.approx(0.0)
    assert p.swing_height_m == pytest.approx(0.14)
    assert p.stance_width_m == pytest.approx(0.25)


@pytest.mark.parametrize("field,value", [("body_height_m", 0.5), ("step_freq_hz", 1.0),
                                          ("body_pitch_rad", -0.5), ("stance_width_m", float("nan"))])
def test_out_of_range_is_a_clear_error(field, value):
    with pytest.raises(ConfigError, match=field):
        BehaviorParams(**{field: value})


def test_from_dict_symbols_and_unknown_keys():
    p = BehaviorParams.from_dict({"h_z": 0.25, "f": 2.0, "gait": "pacing"})
    assert p.body_height_m == 0.25 and p.step_freq_hz == 2.0 and p.gait is Gait.PACE
    with pytest.raises(ConfigError, match="unknown behaviour parameter"):
        BehaviorParams.from_dict({"height": 0.3})
    with pytest.raises(ConfigError, match="unknown gait"):
        BehaviorParams(gait="gallop")


def test_gait_offsets_pair_the_right_feet():
    # FL, FR, RL, RR phase offsets
    assert list(Gait.TROT.foot_phase_offsets) == [0.5, 0.0, 0.0, 0.5]   # FL+RR, FR+RL
    assert list(Gait.BOUND.foot_phase_offsets) == [0.5, 0.5, 0.0, 0.0]  # front, rear
    assert list(Gait.PACE.foot_phase_offsets) == [0.5, 0.0, 0.5, 0.0]   # left, right
    assert list(Gait.PRONK.foot_phase_offsets) == [0.0, 0.0, 0.0, 0.0]


def test_levels_and_grid():
    spec = PARAM_SPECS["body_height_m"]
    assert spec.level_range("medium") == (0.20, 0.30)
    assert spec.level_of(0.22) is Level.MEDIUM
    assert spec.level_of(0.30) is Level.HIGH
    assert Level.parse("very negative") is Level.VERY_LOW
    np.testing.assert_allclose(spec.grid(0.20, 0.30), [0.20, 0.25, 0.30])
    np.testing.assert_allclose(PARAM_SPECS["step_freq_hz"].grid(2.5, 3.0), [2.5, 2.7, 2.9])
    assert math.isclose(PARAM_SPECS["body_pitch_rad"].grid(-0.08, 0.08)[-1], 0.08)
