"""The skill schema: validation, tool-calling schemas, posture preconditions."""

from __future__ import annotations

import pytest

from quadrupedgpt.errors import SkillError
from quadrupedgpt.skills.registry import (
    SKILLS,
    Posture,
    SkillCall,
    check_preconditions,
    repair_preconditions,
    tool_schemas,
    validate_call,
)


def test_builtin_skills():
    assert set(SKILLS) == {"navigate_to", "sit_down", "stand_up", "squat_down", "lift_up_paw", "shake_body",
                           "speaking", "greet"}


def test_unknown_skill_suggests():
    with pytest.raises(SkillError, match="did you mean sit_down"):
        validate_call("sit", {})
    with pytest.raises(SkillError, match="unknown skill"):
        validate_call({"evil": 1}, {})


@pytest.mark.parametrize("name, args, msg", [
    ("speaking", {}, "missing required argument 'text'"),
    ("speaking", {"text": 3}, "must be a string"),
    ("speaking", {"text": "  "}, "must not be empty"),
    ("speaking", {"text": "hi", "volume": 9}, "unknown argument"),
    ("navigate_to", {"instruction": "go", "through": "grass"}, "list of short strings"),
    ("navigate_to", {"instruction": "go", "cautious": "yes"}, "true or false"),
    ("navigate_to", {"instruction": "go", "goal": {"color": "red"}}, "not a valid goal"),
    ("sit_down", ["x"], "must be a JSON object"),
])
def test_bad_arguments(name, args, msg):
    with pytest.raises(SkillError, match=msg):
        validate_call(name, args)


def test_valid_navigation_is_cleaned():
    call = validate_call("navigate_to", {"instruction": " find it ", "through": ["Grass ", ""],
                                         "goal": {"category": "ball", "color": "red"}})
    assert call.args["instruction"] == "find it" and call.args["through"] == ["grass"]
    assert call.args["goal"]["category"] == "ball" and call.args["goal"]["ordinal"] is None


def test_tool_schemas():
    tools = {t["function"]["name"]: t["function"] for t in tool_schemas()}
    assert set(tools) == set(SKILLS)
    assert tools["speaking"]["parameters"]["required"] == ["text"]
    assert tools["navigate_to"]["parameters"]["properties"]["through"]["type"] == "array"
    assert tools["sit_down"]["parameters"]["properties"] == {}


def test_preconditions_and_repair():
    seq = [SkillCall(name=n) for n in ("sit_down", "shake_body", "squat_down", "greet")]
    problems = check_preconditions(seq)
    assert len(problems) == 3 and "shake_body needs the robot standing" in problems[0]
    assert "greet needs the robot sitting or standing, but it is crouching" in problems[2]
    fixed = repair_preconditions(seq)
    assert [c.name for c in fixed] == ["sit_down", "stand_up", "shake_body", "squat_down", "stand_up", "greet"]
    assert check_preconditions(fixed) == []
    assert check_preconditions([SkillCall(name="lift_up_paw")], start=Posture.SITTING) == []
