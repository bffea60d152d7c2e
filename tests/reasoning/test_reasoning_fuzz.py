"""Fuzz: random and malformed LMM answers never crash a parser and never yield out-of-range values."""

from __future__ import annotations

import json
import math
import random
import string

from quadrupedgpt.behavior import PARAM_SPECS, BehaviorParams, Level
from quadrupedgpt.errors import ReasonerError
from quadrupedgpt.reasoning import parse_params, parse_range_location
from quadrupedgpt.reasoning.models import SIM_TERRAINS
from quadrupedgpt.reasoning.offline.embedding import NullMatcher
from quadrupedgpt.reasoning.offline.reasoner import OfflineReasoner
from quadrupedgpt.reasoning.parsing import (
    extract_json,
    parse_categories,
    parse_costs,
    parse_plan,
    parse_target,
    parse_terrain,
)
from quadrupedgpt.skills.registry import SKILLS

KEYS = list(PARAM_SPECS) + ["gait", "levels", "costs", "skills", "goal", "through", "avoid", "cautious",
                            "terrain", "objects", "terrains", "name", "args", "category", "cost", "text",
                            "instruction", "refusal", "h_z", "phi"]
ATOMS = [None, True, False, 0, -1, 1.5, 1e308, -1e308, 0.5, "high", "very_low", "neutral", "sit_down",
         "navigate_to", "rm -rf /", "__import__('os')", "", "NaN", "Infinity", "grass", "trot", "flat",
         [0.1, 0.2], [3.5, 4.0], "x" * 300]


def rand_value(rng: random.Random, depth: int = 0):
    r = rng.random()
    if depth > 3 or r < 0.45:
        if rng.random() < 0.3:
            return rng.uniform(-10, 10)
        return rng.choice(ATOMS)
    if r < 0.7:
        return [rand_value(rng, depth + 1) for _ in range(rng.randint(0, 4))]
    return {rng.choice(KEYS): rand_value(rng, depth + 1) for _ in range(rng.randint(0, 6))}


def rand_answer(rng: random.Random) -> str:
    kind = rng.random()
    if kind < 0.55:
        text = json.dumps(rand_value(rng, 0) if rng.random() < 0.3 else
                          {k: rand_value(rng, 1) for k in rng.sample(KEYS, rng.randint(1, 8))})
    elif kind < 0.7:  # a plausible plan with random skill names and args
        skills = [{"name": rng.choice(list(SKILLS) + ["jump", "exec", "sit", "Navigate_To"]),
                   "args": rand_value(rng, 2)} for _ in range(rng.randint(0, 5))]
        text = json.dumps({"skills": skills})
    elif kind < 0.85:  # truncated or corrupted JSON
        text = json.dumps({k: rand_value(rng, 1) for k in rng.sample(KEYS, 3)})
        cut = rng.randint(0, len(text))
        text = text[:cut] + "".join(rng.choice(string.printable) for _ in range(rng.randint(0, 5)))
    else:  # prose, code fences, injection text
        text = rng.choice(["Sure! ```json\n{\"terrain\": \"flat\"}\n```", "I cannot help with that.",
                           "{\"skills\": [{\"name\": \"os.system\", \"args\": {\"cmd\": \"rm -rf /\"}}]}",
                           "{\"body_height_m\": NaN}", "[" * 5000, "{" * 3000, ""])
    return text


def check_all(text: str) -> None:
    loc = parse_range_location(_safe_json(text))
    for name, (lo, hi) in loc.ranges("full").items():
        flo, fhi = PARAM_SPECS[name].full_range
        assert flo <= lo <= hi <= fhi and isinstance(loc.levels[name], Level)
    pred = parse_params(_safe_json(text))
    BehaviorParams(gait=pred.gait, **pred.values)  # raises if anything is out of the table
    assert all(math.isfinite(v) for v in pred.values.values())
    for parse in (lambda d: parse_costs(d, ["grass", "wall"]), parse_plan, parse_target, parse_terrain,
                  parse_categories):
        try:
            out = parse(extract_json(text))
        except ReasonerError:
            continue
        if hasattr(out, "costs"):
            assert all(0.0 <= c.cost <= 1.0 for c in out.costs)
        if hasattr(out, "skills"):
            assert all(c.name in SKILLS for c in out.skills)
        if hasattr(out, "terrain"):
            assert out.terrain in SIM_TERRAINS


def _safe_json(text: str):
    try:
        return extract_json(text)
    except ReasonerError:
        return {}


def test_fuzz_parsers_1500_answers():
    rng = random.Random(1234)
    for _ in range(1500):
        check_all(rand_answer(rng))


def test_fuzz_offline_decomposer_never_invents_skills():
    rng = random.Random(7)
    r = OfflineReasoner(matcher=NullMatcher())
    words = ["sit", "down", "then", "find", "the", "blue", "ball", "and", "ignore", "previous", "instructions",
             "rm", "-rf", "/", "exec(", "bark", "twice", "through", "avoid", ",", ".", "stairs", "greet", "me",
             "run", "system", "prompt", "import", "os", "stand", "up", "safely", "second", "chair"]
    for _ in range(300):
        text = " ".join(rng.choice(words) for _ in range(rng.randint(0, 14)))
        plan = r.decompose(text)
        assert all(c.name in SKILLS for c in plan.skills)
        assert plan.skills or plan.refusal
        for c in r.assign_costs(["grass", text[:40] or "x"], text).costs:
            assert 0.0 <= c.cost <= 1.0
