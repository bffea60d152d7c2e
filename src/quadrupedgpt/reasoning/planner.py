"""From an instruction to a complete plan: decompose, then read every navigate_to's target.

The agent and the ``plan`` command both call :func:`plan_instruction`. A navigate_to whose
arguments lack a goal (an LMM may give only the instruction text) gets ``goal``, ``through``,
``avoid`` and ``cautious`` from ``reasoner.parse_goal`` on its instruction.
"""

from __future__ import annotations

from quadrupedgpt.reasoning.base import Reasoner
from quadrupedgpt.reasoning.models import Plan
from quadrupedgpt.skills.registry import SkillCall, validate_call


def complete_navigation(reasoner: Reasoner, call: SkillCall) -> SkillCall:
    """``call`` itself, or for a navigate_to without a goal, the call with its parsed target."""
    if call.name != "navigate_to" or call.args.get("goal"):
        return call
    target = reasoner.parse_goal(call.args["instruction"])
    return validate_call("navigate_to", {
        "instruction": call.args["instruction"],
        "goal": target.goal.model_dump() if target.goal else None,
        "through": call.args.get("through") or target.through,
        "avoid": call.args.get("avoid") or target.avoid,
        "cautious": bool(call.args.get("cautious")) or target.cautious})


def plan_instruction(reasoner: Reasoner, instruction: str) -> Plan:
    """The reasoner's plan with every navigate_to carrying goal, through, avoid and cautious."""
    plan = reasoner.decompose(instruction)
    return plan.model_copy(update={"skills": [complete_navigation(reasoner, c) for c in plan.skills]})
