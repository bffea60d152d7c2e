"""Issue 15, the plan side: several goals, ordinals, "near" references, and honest refusals."""

from __future__ import annotations

import pytest

from quadrupedgpt.agent.report import describe_call, format_call
from quadrupedgpt.errors import SkillError
from quadrupedgpt.reasoning import plan_instruction
from quadrupedgpt.reasoning.models import Goal, goal_text
from quadrupedgpt.reasoning.offline.reasoner import OfflineReasoner
from quadrupedgpt.reasoning.parsing import InvalidAnswer, parse_plan, parse_target
from quadrupedgpt.reasoning.plan_cli import format_plan
from quadrupedgpt.reasoning.planner import complete_navigation
from quadrupedgpt.skills.registry import SKILLS, check_preconditions, tool_schemas, validate_call


@pytest.fixture(scope="module")
def offline() -> OfflineReasoner:
    return OfflineReasoner()


def nav(goal: str, through=(), avoid=(), cautious=False):
    return ("navigate_to", goal, list(through), list(avoid), cautious)


def short(plan):
    """Each call as a name, or for a navigate_to (name, goal text, through, avoid, cautious)."""
    assert plan.refusal is None, plan.refusal
    out = []
    for c in plan.skills:
        a = c.args
        out.append(nav(goal_text(a["goal"]), a["through"], a["avoid"], a["cautious"])
                   if c.name == "navigate_to" else c.name)
    assert not check_preconditions(plan.skills)
    return out


@pytest.mark.parametrize("text, expected", [
    # several goals in one instruction, in order
    ("go to the chair and then to the table", [nav("chair"), nav("table")]),
    ("go to the plant, then to the cabinet", [nav("plant"), nav("cabinet")]),
    ("find the table, then find the blue clothes", [nav("table"), nav("blue clothes")]),
    ("go to the chair and the table", [nav("chair"), nav("table")]),
    ("go to the chair, then the cabinet, and the sofa, after that to the red ball",
     [nav("chair"), nav("cabinet"), nav("sofa"), nav("red ball")]),
    ("go to the chair, afterwards the table, finally the door", [nav("chair"), nav("table"), nav("door")]),
    ("find the red and blue ball", [nav("blue red ball")]),                 # one two-coloured ball
    ("find the red and blue balls", [nav("red ball"), nav("blue ball")]),
    # modifiers stay with their goal
    ("walk through the grass to the blue clothes, then go to the table",
     [nav("blue clothes", through=["grass"]), nav("table")]),
    ("go to the chair, then to the table without stepping on the grass",
     [nav("chair"), nav("table", avoid=["grass"])]),
    ("sit next to the sofa", [nav("sofa"), "sit_down"]),
    ("go next to the sofa", [nav("sofa")]),
    # ordinals
    ("go to the second clothes", [nav("clothes #2")]),
    ("find the third ball", [nav("ball #3")]),
    ("go to the last chair", [nav("chair #-1")]),
    ("find the first red clothes", [nav("red clothes #1")]),
    # relations answerable from the map
    ("go to the clothes nearest the bed", [nav("clothes near bed")]),
    ("go to the clothes, the one nearest the bed", [nav("clothes near bed")]),
    ("find the ball closest to the sofa", [nav("ball near sofa")]),
    ("go to the chair next to the table", [nav("chair near table")]),
    # filler and negation
    ("please find the ball, thank you", [nav("ball")]),
    ("don't bark, sit down", ["sit_down"]),
])
def test_issue_phrasings(offline, text, expected):
    assert short(plan_instruction(offline, text)) == expected


def test_instructions_keep_the_users_words(offline):
    plan = offline.decompose("Walk through the grass to the blue clothes, then go to the table without "
                             "stepping on the mud")
    assert [c.args["instruction"] for c in plan.skills] == [
        "walk through the grass to the blue clothes", "go to the table without stepping on the mud"]
    plan = offline.decompose("go to the chair and then to the table")
    assert [c.args["instruction"] for c in plan.skills] == ["go to the chair", "go to the table"]


@pytest.mark.parametrize("text, quoted", [
    ("dance", "'dance'"),
    ("sit down and reboot", "'reboot'"),
    ("go to the chair, then dance", "'dance'"),
    ("go to the one nearest the bed", "'go to the one nearest the bed (which object?)'"),
    ("the last chair", "'the last chair'"),
    ("sit down, then the table", "'the table'"),
])
def test_uncovered_parts_refuse_the_plan(offline, text, quoted):
    plan = offline.decompose(text)
    assert plan.skills == [] and plan.refusal.startswith(f"cannot do {quoted}")
    assert "go to / find <object>" in plan.refusal and "sit_down" in plan.refusal


def test_screening_refusals_still_come_first(offline):
    plan = offline.decompose("go to the chair; import os")
    assert plan.skills == [] and "code, shell commands" in plan.refusal


def test_parse_goal_reads_ordinal_and_near(offline):
    t = offline.parse_goal("walk over the grass to the second red clothes nearest the bed")
    assert t.goal.model_dump(exclude={"phrase"}) == {"category": "clothes", "color": "red", "ordinal": 2,
                                                     "near": "bed", "attributes": []}
    assert t.through == ["grass"]
    assert offline.parse_goal("go to the chair behind the door").goal.attributes == ["behind door"]
    assert offline.parse_goal("reach the lawn by bypassing the stairs").goal.near is None


def test_complete_navigation_fills_ordinal_and_near(offline):
    call = complete_navigation(offline, validate_call("navigate_to", {"instruction": "find the last ball by the sofa"}))
    assert (call.args["goal"]["ordinal"], call.args["goal"]["near"]) == (-1, "sofa")


def test_printed_plans_show_ordinal_and_near(offline):
    plan = plan_instruction(offline, "go to the second clothes, then find the ball closest to the sofa")
    assert format_call(plan.skills[0]) == "navigate_to('go to the second clothes', goal=clothes #2)"
    assert format_call(plan.skills[1]) == "navigate_to('find the ball closest to the sofa', goal=ball near sofa)"
    assert format_plan(plan).splitlines() == [
        "1. navigate_to('go to the second clothes')", "   goal: clothes #2; through: -; avoid: -",
        "2. navigate_to('find the ball closest to the sofa')", "   goal: ball near sofa; through: -; avoid: -"]


def test_describe_call_reads_back_to_the_same_goal(offline):
    call = validate_call("navigate_to", {"instruction": "go to the clothes", "through": ["grass"], "cautious": True,
                                         "goal": {"category": "clothes", "color": "red", "ordinal": -1,
                                                  "near": "bed"}})
    text = describe_call(call)
    assert text == "go to the last red clothes nearest the bed, through the grass, carefully"
    again = offline.decompose(text).skills[0].args
    assert {k: again[k] for k in ("through", "avoid", "cautious")} == {"through": ["grass"], "avoid": [],
                                                                       "cautious": True}
    assert Goal(**again["goal"]).model_dump(exclude={"phrase"}) == Goal(**call.args["goal"]).model_dump(
        exclude={"phrase"})
    same = validate_call("navigate_to", {"instruction": "find the second chair",
                                         "goal": {"category": "chair", "ordinal": 2}})
    assert describe_call(same) == "find the second chair"


def test_goal_schema_has_near_and_is_closed():
    goal = {t["function"]["name"]: t["function"] for t in tool_schemas()}["navigate_to"]["parameters"][
        "properties"]["goal"]
    assert goal["properties"]["near"]["type"] == ["string", "null"]
    assert goal["properties"]["ordinal"]["minimum"] == -1 and goal["additionalProperties"] is False


@pytest.mark.parametrize("goal, msg", [
    ({"category": "ball", "ordinal": 0}, "ordinal counts from 1"),
    ({"category": "ball", "ordinal": "2"}, "ordinal"),
    ({"category": "ball", "ordinal": True}, "ordinal"),
    ({"category": "ball", "ordinal": 99}, "ordinal"),
    ({"category": "ball", "near": "$(rm -rf)"}, "near"),
    ({"category": "ball", "near": 3}, "near"),
    ({"category": "ball", "nearest": "bed"}, "nearest"),
])
def test_lmm_goals_are_validated(goal, msg):
    data = {"skills": [{"name": "navigate_to", "args": {"instruction": "find the ball", "goal": goal}}]}
    with pytest.raises(InvalidAnswer, match=msg):
        parse_plan(data)
    with pytest.raises(SkillError, match="not a valid goal"):
        validate_call("navigate_to", {"instruction": "find the ball", "goal": goal})


def test_lmm_goal_with_ordinal_and_near_is_kept():
    plan = parse_plan({"skills": [{"name": "navigate_to", "args": {
        "instruction": "find the second ball by the sofa",
        "goal": {"category": "Ball", "color": None, "ordinal": 2, "near": "Sofa", "attributes": []}}}]})
    assert plan.skills[0].args["goal"]["near"] == "sofa" and plan.skills[0].args["goal"]["ordinal"] == 2
    target = parse_target({"goal": {"category": "ball", "ordinal": -1, "near": "bed"}, "through": [],
                           "avoid": [], "cautious": False})
    assert (target.goal.ordinal, target.goal.near) == (-1, "bed")


def test_only_allowed_skills_refuses_what_is_not_allowed(offline):
    plan = offline.decompose("sit down, then bark", skills=[SKILLS["sit_down"], SKILLS["stand_up"]])
    assert plan.skills == [] and "speaking (not available here)" in plan.refusal
