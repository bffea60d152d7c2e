"""The agent benchmark: the shipped tasks agree with the planner, judging against ground truth, the
unreachable-target world, and one episode through the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

from quadrupedgpt import cli
from quadrupedgpt.agent.report import AgentReport, StepOutcome
from quadrupedgpt.bench.agent_tasks import AgentTask, bench_world, example_task, judge, load_tasks
from quadrupedgpt.errors import ConfigError
from quadrupedgpt.reasoning import make_reasoner, plan_instruction
from quadrupedgpt.skills.registry import validate_call
from quadrupedgpt.skills.runner import SkillResult


def test_shipped_tasks_are_many_multi_step_and_match_the_plans():
    tasks = load_tasks()
    doable = [t for t in tasks if t.stop is None]
    assert len(doable) >= 10 and all(len(t.skills) >= 2 for t in doable)
    assert len({t.id for t in tasks}) == len(tasks)
    r = make_reasoner()
    for t in doable:
        assert tuple(c.name for c in plan_instruction(r, t.instruction).skills) == t.skills, t.id
        if t.near:                               # the target exists in the task's world
            world = bench_world(t.world, 0)
            assert any(i.category == t.near["category"] for i in world.instances.values())
    assert {t.stop for t in tasks if t.stop} == {"not_found", "no_reachable_goal"}


def test_the_unreachable_worlds_leave_no_way_round():
    world = bench_world("stairs_wall", 0)
    [stairs] = world.footprints("stairs").values()
    ys = np.linspace(0.05, 5.95, 60)                 # a line across the hall at the stairs' centre
    assert stairs.contains(np.stack([np.full_like(ys, 5.0), ys], 1)).all()
    world = bench_world("clothes_on_grass", 0)
    [grass], [clothes] = world.footprints("grass").values(), world.footprints("clothes").values()
    ring = np.asarray(clothes.polygon)               # every corner of the clothes lies on the lawn, 1 m in
    assert grass.contains(ring).all() and (grass.distance(ring + [1.0, 0.0]) == 0).all()


def _report(names: list[str], ok: bool = True, status: str = "done", reason: str = "") -> AgentReport:
    steps = [StepOutcome(validate_call(n, {"instruction": "x"} if n == "navigate_to" else None),
                         SkillResult(ok, "", 0.0, 1.0, {}, n), "plan", 0.1) for n in names]
    return AgentReport("x", steps=steps, status=status, reason=reason)


def test_judge_uses_the_world_footprints_and_the_posture():
    task = example_task()
    world = bench_world("bed_grass_clothes", 0)
    [blue] = [i for i in world.instances.values() if i.category == "clothes" and i.attributes.get("colour") == "blue"]
    centre = np.asarray(blue.footprint.polygon).mean(axis=0)
    names = list(task.skills)
    assert judge(task, _report(names), world, centre - [0.3, 0.0], "sitting") == (True, [])
    ok, why = judge(task, _report(names), world, centre - [1.5, 0.0], "sitting")
    assert not ok and "m from the blue clothes" in why[0]
    ok, why = judge(task, _report(names), world, centre, "standing")
    assert not ok and why == ["ended standing, expected sitting"]
    nowhere = AgentTask("x", "bed_grass_clothes", "go to the piano", ("sit_down",), near={"category": "piano"})
    with pytest.raises(ConfigError, match="has no piano"):
        judge(nowhere, _report(["sit_down"]), world, centre, "sitting")
    ok, why = judge(task, _report(names[:3], status="stopped", reason="navigate_to failed"), world, centre, "sitting")
    assert not ok and "stopped" in why[0]
    stop = AgentTask("n", "bed_grass_clothes", "find the elephant", (), stop="no_reachable_goal", never=("sit_down",))
    assert judge(stop, _report(["navigate_to"], False, "stopped", "no_reachable_goal: x"), world, centre, None)[0]
    assert not judge(stop, _report(["navigate_to", "sit_down"], False, "stopped", "no_reachable_goal"), world,
                     centre, None)[0]


def _walks(*walks: dict) -> AgentReport:
    steps = [StepOutcome(validate_call("navigate_to", {"instruction": "x"}), SkillResult(True, "", 0.0, 1.0, w,
                                                                                          "navigate_to"), "plan", 0.1)
             for w in walks]
    return AgentReport("x", steps=steps, status="done")


def _centre(world, category, colour=None):
    [inst] = [i for i in world.instances.values() if i.category == category
              and colour in (None, i.attributes.get("colour"))]
    return np.asarray(inst.footprint.polygon).mean(axis=0)


def test_judge_checks_every_goal_in_order_with_the_ordinal_from_each_walks_start():
    world = bench_world("bed_grass_clothes", 0)
    start = np.array([1.0, 3.0])
    # from the start the clothes are, nearest first: yellow (5.6, 0.8), blue (7.1, 3.0), red (6.8, 5.2)
    yellow, blue, table = _centre(world, "clothes", "yellow"), _centre(world, "clothes", "blue"), _centre(world, "table")
    task = AgentTask("m", "bed_grass_clothes", "x", ("navigate_to", "navigate_to"),
                     goals=({"category": "clothes", "ordinal": 2}, {"category": "table"}))
    walk = lambda a, b: {"start_xy": list(a), "end_xy": list(b - [0.3, 0.0]), "trajectory": []}
    assert judge(task, _walks(walk(start, blue), walk(blue, table)), world, table, None) == (True, [])
    ok, why = judge(task, _walks(walk(start, yellow), walk(yellow, table)), world, table, None)
    assert not ok and len(why) == 1 and why[0].startswith("walk 1 ended") and why[0].endswith("from 'clothes' #2")
    ok, why = judge(task, _walks(walk(start, blue)), world, blue, None)          # the second goal was dropped
    assert not ok and "1 successful walk(s), expected 2" in why[-1]


def test_judge_measures_through_from_the_walked_trajectory():
    world = bench_world("bed_grass_clothes", 0)       # the bed spans x 2.45..4.35 at y 3
    task = AgentTask("t", "bed_grass_clothes", "x", ("navigate_to",), through=("bed",))
    across = {"trajectory": [[0.2 * k, 1.0 + 0.2 * k, 3.0] for k in range(30)]}        # x 1.0 .. 6.8
    onto = {"trajectory": [[0.2 * k, 1.0 + 0.1 * k, 3.0] for k in range(25)]}          # x 1.0 .. 3.4: stays on it
    around = {"trajectory": [[0.2 * k, 1.0 + 0.2 * k, 1.2] for k in range(30)]}        # south of the bed
    assert judge(task, _walks(across), world, np.zeros(2), None) == (True, [])
    assert judge(task, _walks(onto), world, np.zeros(2), None)[1] == [
        "the walk did not go through the bed (entered but did not leave)"]
    assert judge(task, _walks(around), world, np.zeros(2), None)[1] == [
        "the walk did not go through the bed (never entered)"]


def test_bench_agent_cli_writes_the_report(tmp_path, capsys):
    rc = cli.main(["bench", "agent", "--seeds", "0", "--only", "a01", "--workers", "1", "--out-dir", str(tmp_path)])
    assert rc == 0
    rows = json.loads((tmp_path / "agent.json").read_text())
    assert [(r["id"], r["success"]) for r in rows] == [("a01", True)]
    assert rows[0]["skills"] == ["sit_down", "lift_up_paw", "stand_up"]
    md = (tmp_path / "agent.md").read_text()
    assert "| tasks shipped (`bench/data/agent_tasks.jsonl`), all | 1/1 (100 %) |" in md
