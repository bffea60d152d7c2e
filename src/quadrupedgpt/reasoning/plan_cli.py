"""``quadrupedgpt plan "<instruction>"``: print the skill sequence an instruction decomposes into.

For each navigate_to it also prints the parsed goal and the categories to go through or avoid.
``--json`` prints one object: ``{"skills": [{"name": ..., "args": {...}}, ...]}`` (plus
``"refusal"`` when the reasoner refused and ``"warnings"``, e.g. words no skill matches).
"""

from __future__ import annotations

import argparse
import json

from quadrupedgpt.outputs import check_text
from quadrupedgpt.reasoning.cli_args import add_reasoner_arguments, reasoner_from_args
from quadrupedgpt.reasoning.models import Plan, goal_text
from quadrupedgpt.reasoning.planner import plan_instruction


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("instruction", help='what to do, e.g. "sit down, then find the red ball"')
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    add_reasoner_arguments(parser)


def format_plan(plan: Plan) -> str:
    """The plan as numbered lines for a person."""
    if plan.refusal and not plan.skills:
        return f"refused: {plan.refusal}"
    lines = []
    for i, call in enumerate(plan.skills, 1):
        if call.name == "navigate_to":
            a = call.args
            lines.append(f"{i}. navigate_to({a['instruction']!r})")
            lines.append(f"   goal: {goal_text(a.get('goal'))}; through: {', '.join(a.get('through') or []) or '-'}"
                         f"; avoid: {', '.join(a.get('avoid') or []) or '-'}"
                         + ("; cautious" if a.get("cautious") else ""))
        else:
            args = ", ".join(f"{k}={v!r}" for k, v in call.args.items())
            lines.append(f"{i}. {call.name}({args})")
    return "\n".join(lines + [f"note: {w}" for w in plan.warnings])


def run(args: argparse.Namespace) -> int:
    check_text(args.instruction, "the instruction")
    plan = plan_instruction(reasoner_from_args(args), args.instruction)
    print(json.dumps(plan.to_json_dict()) if args.json else format_plan(plan))
    return 0 if plan.skills else 1
