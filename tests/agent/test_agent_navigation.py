"""The agent with the navigation layer's real navigate_to (a short timeout keeps it quick): its reasoner
questions land in the trace, its ending reaches the agent, the final maps are drawn."""

from __future__ import annotations

import pytest

from quadrupedgpt.agent import Agent, AgentConfig
from quadrupedgpt.agent_navigation import NavigationOptions, attach_navigation, save_final_maps
from quadrupedgpt.agent_session import SessionConfig, SimSession
from quadrupedgpt.reasoning import make_reasoner

navigation = pytest.importorskip("quadrupedgpt.navigation")


def test_navigate_to_runs_the_closed_loop_and_maps_are_saved(tmp_path):
    session = SimSession(SessionConfig(world="bed_grass_clothes"))
    agent = Agent(make_reasoner(), session.runner, config=AgentConfig(max_replans=0))
    options = NavigationOptions(nav_config=navigation.NavConfig(timeout_s=2.0))
    handle = attach_navigation(session.runner, session.world, agent.reasoner, options)
    x0 = float(session.sim.data.qpos[0])
    report = agent.execute("walk through the bed and grass, find the blue clothes, then sit down")
    nav = [s for s in report.steps if s.call.name == "navigate_to"]
    assert nav and nav[0].result.data["ending"] == "timeout"            # 2 s cannot get there
    assert report.status == "stopped" and "timeout" in report.reason and len(nav) == 1
    assert "sit_down" not in [s.call.name for s in report.steps]
    assert float(session.sim.data.qpos[0]) > x0 + 0.2                    # it walked east, towards the bed
    methods = [e["method"] for e in agent.trace.of_kind("reasoner_call")]
    assert "parse_goal" in methods and "assign_costs" in methods         # navigation's questions are traced
    files = save_final_maps(handle, tmp_path)
    assert [f.name for f in files] == ["semantic_map.png", "cost_map.png"] and all(f.stat().st_size > 10_000 for f in files)
