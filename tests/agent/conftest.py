"""Agent tests reuse the reasoning tests' loopback OpenAI-compatible server (the one fake: the remote
LMM) and add a test double for navigate_to, the navigation layer's skill (another component's
boundary), so that the agent's loop is tested without the walking navigation."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from quadrupedgpt.skills.registry import SkillCall
from quadrupedgpt.skills.runner import Outcome
from quadrupedgpt.skills.sim_runner import SimSkillRunner

_spec = importlib.util.spec_from_file_location(
    "reasoning_conftest", Path(__file__).resolve().parent.parent / "reasoning" / "conftest.py")
_reasoning = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_reasoning)
LoopbackLLM = _reasoning.LoopbackLLM
llm_server = _reasoning.llm_server


class FakeNavigateTo:
    """Test double of navigate_to: holds the posture for ``hold_s`` of simulated time (so the robot's
    clock moves), records each call's arguments and returns the scripted outcomes in turn (the last
    one repeats)."""

    def __init__(self, *outcomes: Outcome, hold_s: float = 0.5) -> None:
        self.outcomes = list(outcomes) or [Outcome(True, "", {"ending": "reached"})]
        self.calls: list[dict] = []
        self.hold_s = hold_s

    def __call__(self, runner: SimSkillRunner, call: SkillCall) -> Outcome:
        self.calls.append(dict(call.args))
        runner.hold(self.hold_s)
        return self.outcomes[min(len(self.calls), len(self.outcomes)) - 1]


@pytest.fixture
def fake_nav():
    return FakeNavigateTo
