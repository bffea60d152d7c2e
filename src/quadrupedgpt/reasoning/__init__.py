"""Reasoning: the Reasoner protocol, an OpenAI-compatible LMM client, the offline reasoner, prompts.

>>> from quadrupedgpt.reasoning import make_reasoner
>>> r = make_reasoner()                      # the offline reasoner
>>> [c.name for c in r.decompose("sit down, then greet me").skills]
['sit_down', 'greet']
"""

from quadrupedgpt.reasoning.aggregation import average_params, majority_vote
from quadrupedgpt.reasoning.base import REASONERS, ImageInput, Reasoner, ReasonerConfig, make_reasoner
from quadrupedgpt.reasoning.lenient import parse_params, parse_range_location
from quadrupedgpt.reasoning.models import (
                                           SIM_TERRAINS,
                                           CategoryCost,
                                           CategoryList,
                                           CostAssignment,
                                           Goal,
                                           NavigationTarget,
                                           ParamPrediction,
                                           Plan,
                                           RangeLocation,
                                           TerrainMatch,
)
from quadrupedgpt.reasoning.planner import plan_instruction

__all__ = [
    "REASONERS", "SIM_TERRAINS", "CategoryCost", "CategoryList", "CostAssignment", "Goal", "ImageInput",
    "NavigationTarget", "ParamPrediction", "Plan", "RangeLocation", "Reasoner", "ReasonerConfig",
    "TerrainMatch", "average_params", "majority_vote", "make_reasoner", "parse_params",
    "parse_range_location", "plan_instruction",
]
