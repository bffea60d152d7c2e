"""The agent with the navigation layer's real navigate_to (a short timeout keeps it quick): its reasoner
questions and the walk's status changes land in the trace, its ending reaches the agent, the walk takes
the plan's goal without reading the words again, every walk of the run fuses into one map, and that
map is drawn."""

from __future__ import annotations

import pytest

from quadrupedgpt.agent import Agent, AgentConfig
from quadrupedgpt.agent.navigation import NavigationOptions, attach_navigation, save_final_maps
from quadrupedgpt.agent.session import SessionConfig, SimSession
from quadrupedgpt.reasoning import make_reasoner

navigation = pytest.importorskip("quadrupedgpt.navigation")


def test_navigate_to_runs_the_closed_loop_and_maps_are_saved(tmp_path):
    session = SimSession(SessionConfig(world="bed_grass_clothes"))
    agent = Agent(make_reasoner(), session.runner, config=AgentConfig(max_replans=0))
    options = NavigationOptions(nav_config=navigation.NavConfig(timeout_s=2.0))
    run_map = attach_navigation(session.runner, session.world, agent.reasoner, options, agent.trace)
    x0 = float(session.sim.data.qpos[0])
    report = agent.execute("walk through the bed and grass, find the blue clothes, then sit down")
    nav = [s for s in report.steps if s.call.name == "navigate_to"]
    assert nav and nav[0].result.data["ending"] == "timeout"            # 2 s cannot get there
    assert report.status == "stopped" and "timeout" in report.reason and len(nav) == 1
    assert "sit_down" not in [s.call.name for s in report.steps]
    assert float(session.sim.data.qpos[0]) > x0 + 0.2                    # it walked east, towards the bed
    methods = [e["method"] for e in agent.trace.of_kind("reasoner_call")]
    # the plan's goal is used as it is: the walk asks the reasoner only for its costs
    assert "assign_costs" in methods and "parse_goal" not in methods
    assert nav[0].result.data["goal"] == "'blue clothes'"
    status = agent.trace.of_kind("nav_status")
    assert status and status[0]["status"] in ("exploring", "to_goal")
    # a second walk of the same run starts on the first walk's map and memory
    first = run_map.mapper
    seen = set(first.memory.categories())
    assert seen, "the first walk saw nothing"
    result = session.runner.run("navigate_to", {"instruction": "go to the table", "goal": {"category": "table"}})
    assert run_map.mapper is first and len(run_map.results) == 2
    assert seen <= set(run_map.mapper.memory.categories())
    assert result.data["goal"] == "'table'"
    files = save_final_maps(run_map, tmp_path, session.world.name)
    assert [f.name for f in files] == ["semantic_map.png", "cost_map.png"] and all(f.stat().st_size > 10_000 for f in files)
