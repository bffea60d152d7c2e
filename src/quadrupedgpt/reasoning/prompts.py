"""The prompt templates (``prompts/*.txt``, ``$name`` placeholders) and the tables they embed.

Parameter tables are rendered from :data:`quadrupedgpt.behavior.PARAM_SPECS`, so prompts and code
share one range table.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from functools import cache
from importlib import resources
from string import Template

from quadrupedgpt.behavior import PARAM_SPECS, PITCH_LEVEL_NAMES, Level
from quadrupedgpt.errors import ReasonerError
from quadrupedgpt.skills.registry import SkillSpec

PROMPT_NAMES = ("system", "locate_ranges", "predict_params", "predict_params_prior", "list_categories",
                "assign_costs", "parse_goal", "match_sim_terrain", "decompose", "choose_values")


@cache
def template(name: str) -> Template:
    """The template ``prompts/<name>.txt``."""
    if name not in PROMPT_NAMES:
        raise ReasonerError(f"unknown prompt {name!r}; allowed: {', '.join(PROMPT_NAMES)}")
    text = resources.files("quadrupedgpt.reasoning").joinpath(f"prompts/{name}.txt").read_text()
    return Template(text)


def render(name: str, **values: str) -> str:
    """The prompt with every ``$placeholder`` filled (a missing one is a bug: KeyError)."""
    return template(name).substitute(**values).strip()


def param_table() -> str:
    """One line per parameter: name, symbol, unit, and the range of each level."""
    lines = []
    for name, spec in PARAM_SPECS.items():
        names = PITCH_LEVEL_NAMES if name == "body_pitch_rad" else tuple(lv.value for lv in Level)
        cells = ", ".join(f"{lv} {lo:g}..{hi:g}" for lv, (lo, hi) in zip(names, spec.levels))
        lines.append(f"- {name} ({spec.symbol}, {spec.unit}; {spec.description}): {cells}")
    return "\n".join(lines)


def param_ranges() -> str:
    """One line per parameter with its full allowed range."""
    return "\n".join(f"- {name} ({spec.symbol}): {spec.full_range[0]:g} to {spec.full_range[1]:g} {spec.unit}"
                     f" ({spec.description})" for name, spec in PARAM_SPECS.items())


def skill_list(skills: Sequence[SkillSpec]) -> str:
    """One line per skill: name, description, argument schema."""
    lines = []
    for s in skills:
        params = s.tool_schema()["function"]["parameters"]
        args = json.dumps(params["properties"]) if params["properties"] else "no arguments"
        req = f" (required: {', '.join(params['required'])})" if params["required"] else ""
        lines.append(f"- {s.name}: {s.description}. Arguments: {args}{req}")
    return "\n".join(lines)


def user_text(text: str, limit: int = 2000) -> str:
    """Untrusted text made safe to put inside ``<user_text>`` tags (tags removed, length capped)."""
    return text.replace("<user_text>", "").replace("</user_text>", "")[:limit]
