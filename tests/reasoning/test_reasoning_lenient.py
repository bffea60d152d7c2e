"""Per-parameter fallback and the paper's aggregation (majority vote for LSS, mean for Auto)."""

from __future__ import annotations

import pytest

from quadrupedgpt.behavior import NUMERIC_PARAMS, Gait, Level
from quadrupedgpt.reasoning import average_params, majority_vote, parse_params, parse_range_location

GOOD = {"body_height_m": "high", "step_freq_hz": "low", "body_pitch_rad": "very_negative",
        "swing_height_m": "high", "stance_width_m": "medium", "gait": "bounding"}


def test_good_answer_with_symbols_and_pitch_names():
    loc = parse_range_location({"levels": {"h_z": "high", "f": "Low", "phi": "very negative",
                                           "h_f": "high", "s_y": "medium"}, "gait": "trot"})
    assert loc.fallback == {} and loc.levels["body_pitch_rad"] == Level.VERY_LOW
    assert loc.ranges()["body_pitch_rad"] == (-0.40, -0.24)
    assert parse_range_location(GOOD).gait == Gait.BOUND


@pytest.mark.parametrize("value, why", [
    ("gigantic", "unknown level"),
    ({"level": "high", "range": [0.1, 0.15]}, "contradicts"),
    ([0.12, 0.35], "spans"),
    (7, "expected a level name"),
    ({"range": ["a", "b"]}, "bad range"),
])
def test_one_bad_parameter_falls_back_alone(value, why):
    loc = parse_range_location({**GOOD, "body_height_m": value})
    assert list(loc.fallback) == ["body_height_m"] and why in loc.fallback["body_height_m"]
    assert loc.levels["body_height_m"] == Level.MEDIUM
    assert loc.ranges("full")["body_height_m"] == (0.10, 0.45)
    assert loc.ranges("medium")["body_height_m"] == (0.20, 0.30)
    assert loc.levels["swing_height_m"] == Level.HIGH and loc.warnings


def test_consistent_range_is_accepted():
    loc = parse_range_location({**GOOD, "body_height_m": {"level": "high", "range": [0.30, 0.40]}})
    assert loc.fallback == {} and loc.levels["body_height_m"] == Level.HIGH


def test_garbage_falls_back_everywhere():
    for junk in (None, [], "high", {"foo": 1}):
        loc = parse_range_location(junk)
        assert set(loc.fallback) == set(NUMERIC_PARAMS) and loc.gait == Gait.TROT


def test_majority_vote():
    a = parse_range_location(GOOD)
    b = parse_range_location({**GOOD, "body_height_m": "very_high", "swing_height_m": "very_low"})
    c = parse_range_location({**GOOD, "body_height_m": "low", "swing_height_m": "nonsense"})
    v = majority_vote([a, b, c])
    assert v.levels["body_height_m"] == Level.HIGH       # low/high/very_high: the median
    assert v.levels["swing_height_m"] == Level.HIGH      # high vs very_low (c fell back): nearer medium
    assert v.levels["step_freq_hz"] == Level.LOW and v.fallback == {}
    all_bad = majority_vote([parse_range_location({}), parse_range_location({})])
    assert set(all_bad.fallback) == set(NUMERIC_PARAMS)


def test_average_and_clipping():
    p1 = parse_params({"h_z": 0.2, "f": 2.0, "phi": 0.0, "h_f": 0.1, "s_y": 0.2})
    p2 = parse_params({"h_z": 0.4, "f": 99, "phi": -5, "h_f": "0.2", "s_y": True})
    assert p2.values["step_freq_hz"] == 4.0 and p2.values["body_pitch_rad"] == -0.40
    # no coercion: a string or a boolean is not a number, so both fall back
    assert {"swing_height_m", "stance_width_m"} <= set(p2.fallback)
    avg = average_params([p1, p2])
    assert avg.values["body_height_m"] == pytest.approx(0.3)
    assert avg.values["stance_width_m"] == pytest.approx(0.2)  # p2 fell back: only p1 counts
    assert avg.params.step_freq_hz == pytest.approx(3.0)
