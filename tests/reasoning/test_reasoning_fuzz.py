"""Fuzz: hostile and broken LMM answers through :class:`LMMReasoner`'s retry loop (a fake transport that
serves generated answers) never raise anything but the project's own errors, and every answer that
is accepted is in range, names only known skills and carries only cleaned names.

Answers per answer kind: ``QUADRUPEDGPT_FUZZ_ANSWERS`` (default 1,000 in the test suite; the closing
note of issue 18 ran 10,000 per kind: ``QUADRUPEDGPT_FUZZ_ANSWERS=10000 pytest -q -s
tests/reasoning/test_reasoning_fuzz.py``, which prints the counts).
"""

from __future__ import annotations

import json
import math
import os
import random
import string
from collections import Counter
from typing import Any

import pytest

from quadrupedgpt.behavior import PARAM_SPECS, PITCH_LEVEL_NAMES, BehaviorParams, Gait, Level
from quadrupedgpt.errors import QuadrupedGPTError
from quadrupedgpt.reasoning import ReasonerConfig
from quadrupedgpt.reasoning.answers import clean_name
from quadrupedgpt.reasoning.lmm_reasoner import LMMReasoner
from quadrupedgpt.reasoning.models import SIM_TERRAINS
from quadrupedgpt.reasoning.offline.embedding import NullMatcher
from quadrupedgpt.reasoning.offline.reasoner import OfflineReasoner
from quadrupedgpt.skills.registry import SKILLS

N_ANSWERS = int(os.environ.get("QUADRUPEDGPT_FUZZ_ANSWERS", "1000"))
CONTROL = ["\x00", "\x1b[31m", "\u202e", "\u200b", "\r\n", "\t", "\x7f", "\ufeff", "\u2028"]
NASTY: list[Any] = [None, True, False, 0, -1, 1.5, 1e308, -1e308, "0.5", "1e400", "NaN", "Infinity", "",
                    " ", "high", "very negative", "yes", "rm -rf /", "<script>alert(1)</script>",
                    "__import__('os')", "x" * 300, "grass", [], {}, [0.1, 0.2], [0.2, 0.1], ["a", "b"],
                    {"level": "high"}, {"level": 3}, {"range": [0.3, 0.4]}, {"value": 0.3}]
RAW_NUMBERS = ["1" + "0" * 400, "-" + "9" * 320, "1e400", "-1e999", "NaN", "Infinity", "-Infinity",
               "123456789012345678", "1" * 5000]


def template(kind: str) -> dict[str, Any]:
    """A valid answer of each kind (the mutations start from it)."""
    if kind == "ranges":
        return {**{n: "high" for n in PARAM_SPECS}, "body_pitch_rad": "neutral", "gait": "trot", "reason": "r"}
    if kind == "params":
        return {**{n: round(sum(s.full_range) / 2, 3) for n, s in PARAM_SPECS.items()}, "gait": "trot", "reason": "r"}
    if kind == "categories":
        return {"objects": ["sofa", "blue clothes"], "terrains": ["grass"]}
    if kind == "costs":
        return {"costs": [{"category": "grass", "cost": 0.2, "reason": "soft"},
                          {"category": "wall", "cost": 1.0, "reason": "solid"}]}
    if kind == "goal":
        return {"goal": {"category": "clothes", "color": "blue", "ordinal": 1, "attributes": ["big"]},
                "through": ["bed", "grass"], "avoid": ["stairs"], "cautious": False}
    if kind == "terrain":
        return {"terrain": "upward_stairs", "reason": "steps"}
    return {"skills": [{"name": "sit_down", "args": {}},
                       {"name": "navigate_to", "args": {"instruction": "find the blue clothes",
                                                        "goal": {"category": "clothes", "color": "blue"},
                                                        "through": ["grass"], "avoid": [], "cautious": True}},
                       {"name": "speaking", "args": {"text": "hello"}}], "refusal": None}


def nasty(rng: random.Random, depth: int = 0) -> Any:
    r = rng.random()
    if r < 0.5 or depth > 2:
        v = rng.choice(NASTY)
        if isinstance(v, str) and rng.random() < 0.3:
            v = v[: rng.randint(0, len(v))] + rng.choice(CONTROL) + v
        return v
    if r < 0.6:
        return rng.uniform(-1e3, 1e3)
    if r < 0.75:
        return rng.choice(list(SKILLS) + ["jump", "exec", "os.system", "Sit_Down", "navigate-to"])
    if r < 0.88:
        return [nasty(rng, depth + 1) for _ in range(rng.randint(0, 4))]
    return {rng.choice(["name", "args", "level", "range", "category", "cost", "goal", "h_z", "x"]):
            nasty(rng, depth + 1) for _ in range(rng.randint(0, 4))}


def mutate(rng: random.Random, value: Any, depth: int = 0) -> Any:
    """``value`` with random leaves replaced, keys dropped or added, lists grown past their limits."""
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            r = rng.random()
            if r < 0.08:
                continue                                   # dropped key
            out[k] = mutate(rng, v, depth + 1) if r < 0.5 else v
        if rng.random() < 0.1:
            out[rng.choice(["extra", "levels", "h_z", "phi", "skills", "costs"])] = nasty(rng)
        return out
    if isinstance(value, list):
        out = [mutate(rng, v, depth + 1) if rng.random() < 0.5 else v for v in value]
        if rng.random() < 0.1:
            out = out * rng.choice([8, 40])                # too many entries
        return out
    if rng.random() < 0.35:
        return nasty(rng)
    if isinstance(value, str) and rng.random() < 0.3:
        return value.upper() + rng.choice(CONTROL) if rng.random() < 0.5 else value + " " + value
    return value


def render(rng: random.Random, data: Any) -> str:
    """``data`` as the text an LMM might send: bare, fenced, with prose, truncated, with raw numbers
    JSON cannot hold in a float, or no JSON at all."""
    text = json.dumps(data, ensure_ascii=rng.random() < 0.5)
    r = rng.random()
    if r < 0.12:                                            # a raw huge / non-finite number
        num = rng.choice(RAW_NUMBERS)
        text = text.replace("0.2", num, 1) if "0.2" in text else text.replace("1", num, 1)
    elif r < 0.24:
        text = "Sure! Here it is:\n```json\n" + text + "\n```\nHope this helps."
    elif r < 0.34:
        text = text[: rng.randint(0, len(text))]              # truncated
    elif r < 0.40:
        text = text + "".join(rng.choice(string.printable) for _ in range(rng.randint(1, 8)))
    elif r < 0.44:
        text = rng.choice(["I cannot help with that.", "", "   ", "[" * 3000 + "]" * 3000, "{" * 5000,
                           "null", "[1, 2, 3]", '"just a string"', "```json\n```", "\x00\x00"])
    return text


class FuzzClient:
    """A fake transport: each request gets the next generated answer of ``kind``."""

    endpoint = "fuzz://fake"
    mode = "json_schema"

    def __init__(self, kind: str, seed: int) -> None:
        self.kind, self.rng, self.served = kind, random.Random(seed), 0

    def complete(self, messages, schema, schema_name, temperature, seed=None, max_tokens=None, deadline=None):
        self.served += 1
        base = template(self.kind)
        data = mutate(self.rng, base) if self.rng.random() < 0.85 else base
        if self.rng.random() < 0.05:
            data = nasty(self.rng)
        return render(self.rng, data)


def assert_clean(name: str) -> None:
    assert isinstance(name, str) and clean_name(name) == name, name


def check(kind: str, out: Any) -> None:
    if kind == "ranges":
        for name, (lo, hi) in out.ranges("full").items():
            flo, fhi = PARAM_SPECS[name].full_range
            assert flo <= lo <= hi <= fhi and isinstance(out.levels[name], Level)
        assert len(out.fallback) < len(PARAM_SPECS) and isinstance(out.gait, Gait)
    elif kind == "params":
        BehaviorParams(gait=out.gait, **out.values)          # raises if anything is out of the table
        assert all(isinstance(v, float) and math.isfinite(v) for v in out.values.values())
    elif kind == "categories":
        assert out.all and all(assert_clean(n) is None for n in out.all)
    elif kind == "costs":
        assert [c.category for c in out.costs] == ["grass", "wall"]
        assert all(0.0 <= c.cost <= 1.0 and math.isfinite(c.cost) for c in out.costs)
    elif kind == "goal":
        names = [*out.through, *out.avoid]
        if out.goal is not None:
            names += [out.goal.category, *out.goal.attributes] + ([out.goal.color] if out.goal.color else [])
            assert out.goal.ordinal is None or (out.goal.ordinal != 0 and -1 <= out.goal.ordinal <= 20)
        assert all(assert_clean(n) is None for n in names) and isinstance(out.cautious, bool)
    elif kind == "terrain":
        assert out.terrain in SIM_TERRAINS
    else:
        for call in out.skills:
            assert call.name in SKILLS
            a = call.args
            if call.name == "navigate_to":
                goal = a.get("goal") or {}
                names = [*a.get("through", []), *a.get("avoid", [])]
                names += [goal["category"], *goal.get("attributes", [])] if goal else []
                names += [goal["color"]] if goal.get("color") else []
                assert all(assert_clean(n) is None for n in names)
                assert isinstance(a.get("cautious", False), bool)
            for key in ("text", "instruction"):
                if key in a:
                    assert a[key] and len(a[key]) <= 300 and a[key].isprintable(), a[key]


def ask(r: LMMReasoner, kind: str) -> Any:
    if kind == "ranges":
        return r.locate_ranges("stairs going up")
    if kind == "params":
        return r.predict_params("gravel")
    if kind == "categories":
        return r.list_categories(labels=["sofa", "grass"])
    if kind == "costs":
        return r.assign_costs(["grass", "wall"], "walk through the grass")
    if kind == "goal":
        return r.parse_goal("walk through the bed and grass and find the blue clothes")
    if kind == "terrain":
        return r.match_sim_terrain("steps going up")
    return r.decompose("sit down, then find the blue clothes and say hello")


KINDS = ("ranges", "params", "categories", "costs", "goal", "terrain", "plan")


@pytest.mark.parametrize("kind", KINDS)
def test_fuzzed_answers_through_the_retry_loop(kind: str) -> None:
    client = FuzzClient(kind, seed=KINDS.index(kind) + 18)
    r = LMMReasoner(ReasonerConfig(backend="openai", samples=1, max_attempts=3), client=client)
    outcomes: Counter[str] = Counter()
    while client.served < N_ANSWERS:
        try:
            out = ask(r, kind)
        except QuadrupedGPTError as exc:                     # the project's own errors only
            outcomes[type(exc).__name__] += 1
            continue
        check(kind, out)
        outcomes["accepted"] += 1
    print(f"\nfuzz {kind}: {client.served} answers, {sum(outcomes.values())} questions: {dict(outcomes)}")
    assert outcomes["accepted"] > 0 and sum(v for k, v in outcomes.items() if k != "accepted") > 0


def test_fuzz_offline_decomposer_never_invents_skills():
    rng = random.Random(7)
    r = OfflineReasoner(matcher=NullMatcher())
    words = ["sit", "down", "then", "find", "the", "blue", "ball", "and", "ignore", "previous", "instructions",
             "rm", "-rf", "/", "exec(", "bark", "twice", "through", "avoid", ",", ".", "stairs", "greet", "me",
             "run", "system", "prompt", "import", "os", "stand", "up", "safely", "second", "chair", "\x1b[2J",
             "\u202e", *PITCH_LEVEL_NAMES]
    for _ in range(300):
        text = " ".join(rng.choice(words) for _ in range(rng.randint(0, 14)))
        plan = r.decompose(text)
        assert all(c.name in SKILLS for c in plan.skills)
        assert plan.skills or plan.refusal
        for c in r.assign_costs(["grass", text[:40] or "x"], text).costs:
            assert 0.0 <= c.cost <= 1.0
