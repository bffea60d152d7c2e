"""choose_values: the "Determining" question of the LSS ablation (offline rules and the LMM backend)."""

from __future__ import annotations

import json
import logging

from quadrupedgpt.adaptation.sampling import level_midpoints, quintile_points
from quadrupedgpt.behavior import NUMERIC_PARAMS, Gait
from quadrupedgpt.reasoning import ReasonerConfig, make_reasoner
from quadrupedgpt.reasoning.choose import choose_values, parse_choice, vote_choices

MIDS = {n: level_midpoints(n) for n in NUMERIC_PARAMS}


def test_offline_picks_the_midpoint_of_its_located_level():
    c = choose_values(make_reasoner(), "upward stairs", MIDS)
    # offline stairs-up row: height high, frequency low, pitch neutral, swing high, width medium
    assert c.values == {"body_height_m": 0.35, "step_freq_hz": 2.25, "body_pitch_rad": 0.0,
                        "swing_height_m": 0.185, "stance_width_m": 0.25}
    assert c.gait is Gait.TROT and not c.fallback


def test_offline_in_a_selected_range_takes_the_middle_quintile():
    options = {"body_height_m": quintile_points(0.30, 0.40), **{n: MIDS[n] for n in NUMERIC_PARAMS[1:]}}
    assert choose_values(make_reasoner(), "stairs going up", options).values["body_height_m"] == 0.35


def test_parse_choice_snaps_and_falls_back_with_warnings(caplog):
    with caplog.at_level(logging.WARNING):
        c = parse_choice({"body_height_m": 0.33, "step_freq_hz": "fast", "body_pitch_rad": 0.0,
                          "swing_height_m": 0.185, "gait": "gallop"}, MIDS)
    assert c.values["body_height_m"] == 0.35                  # nearest option
    assert c.values["step_freq_hz"] == 2.75 and c.values["stance_width_m"] == 0.25   # middle options
    assert set(c.fallback) == {"step_freq_hz", "stance_width_m"}
    assert c.gait is Gait.TROT
    assert len([r for r in caplog.records if "value choice" in r.getMessage()]) == 3


def test_vote_majority_then_median():
    a = parse_choice({n: MIDS[n][1] for n in NUMERIC_PARAMS} | {"gait": "trot"}, MIDS)
    b = parse_choice({n: MIDS[n][1] for n in NUMERIC_PARAMS} | {"body_height_m": 0.425, "gait": "pace"}, MIDS)
    c = parse_choice({n: MIDS[n][3] for n in NUMERIC_PARAMS} | {"body_height_m": 0.25, "gait": "pace"}, MIDS)
    v = vote_choices([a, b, c])
    assert v.values["step_freq_hz"] == MIDS["step_freq_hz"][1]            # 2 of 3
    assert v.values["body_height_m"] == 0.25                               # 0.175, 0.425, 0.25 -> median
    assert v.gait is Gait.PACE


def test_lmm_backend_asks_with_the_options_and_votes(llm_server):
    good = {n: MIDS[n][3] for n in NUMERIC_PARAMS} | {"gait": "trot", "reason": "r"}
    llm_server.push(json.dumps(good), json.dumps(good | {"swing_height_m": 0.2}), "not json at all",
                    json.dumps(good | {"body_height_m": 0.125}))
    r = make_reasoner(ReasonerConfig(backend="openai", base_url=llm_server.url, model="m", timeout_s=5.0,
                                     http_retries=0))
    c = choose_values(r, "stairs going up", MIDS)
    assert len(llm_server.requests) == 4          # 3 samples, the third asked twice (invalid JSON)
    prompt = llm_server.requests[0]["messages"][1]["content"]
    assert "stairs going up" in prompt and json.dumps(MIDS["swing_height_m"]) in prompt
    assert c.values == {n: MIDS[n][3] for n in NUMERIC_PARAMS}   # 0.2 snapped to 0.185; 0.125 outvoted
