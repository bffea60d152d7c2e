"""The offline reasoner: the embedded default backend. Deterministic, no network, no model weights
(except the optional MiniLM matcher for unknown category words).

What it can do: read terrain descriptions and instructions with keyword rules and a lexicon; give
costs, goals, ranges, parameters and plans. What it cannot do: see. Every question that takes an
image ignores it; ``list_categories`` needs the ``labels`` that simulated perception provides.
"""

from __future__ import annotations

from collections.abc import Sequence

from quadrupedgpt.errors import ReasonerError
from quadrupedgpt.reasoning.base import ImageInput, ReasonerConfig
from quadrupedgpt.reasoning.models import (
    CategoryList,
    CostAssignment,
    NavigationTarget,
    ParamPrediction,
    Plan,
    RangeLocation,
    TerrainMatch,
)
from quadrupedgpt.reasoning.offline import costs, decompose, goals, locomotion
from quadrupedgpt.reasoning.offline.embedding import CategoryMatcher, make_matcher
from quadrupedgpt.reasoning.offline.lexicon import canonical, entries, normalise
from quadrupedgpt.reasoning.offline.text import normalise_instruction
from quadrupedgpt.skills.registry import SKILLS, SkillSpec

NO_VISION = ("the offline reasoner cannot see images: pass the labels that simulated perception "
             "provides (labels=[...]), or configure an LMM backend (backend='openai')")


class OfflineReasoner:
    """Rule-based answers to every :class:`~quadrupedgpt.reasoning.base.Reasoner` question."""

    name = "offline"

    def __init__(self, config: ReasonerConfig | None = None,
                 matcher: CategoryMatcher | None = None) -> None:
        self.config = config or ReasonerConfig()
        self._matcher = matcher

    def preflight(self) -> str:
        """Nothing to reach: the offline reasoner always answers."""
        return "offline reasoner: nothing to check"

    @property
    def matcher(self) -> CategoryMatcher:
        """The unknown-word matcher, built on first use (``config.embeddings``)."""
        if self._matcher is None:
            self._matcher = make_matcher(self.config.embeddings)
        return self._matcher

    @staticmethod
    def _text(value: object, what: str) -> str:
        if not isinstance(value, str):
            raise ReasonerError(f"{what} must be text, got {type(value).__name__}")
        return value

    def locate_ranges(self, terrain: str, image: ImageInput | None = None) -> RangeLocation:
        return locomotion.locate(self._text(terrain, "the terrain description"))

    def predict_params(self, terrain: str, image: ImageInput | None = None,
                       prior: bool = False) -> ParamPrediction:
        loc = self.locate_ranges(terrain, image)
        mid = loc.midpoints().to_dict()
        values = {k: v for k, v in mid.items() if k != "gait"}
        return ParamPrediction(values=values, gait=loc.gait, prior=prior,
                               reason=f"midpoints of the located levels: {loc.reason}")

    def list_categories(self, image: ImageInput | None = None,
                        labels: Sequence[str] | None = None) -> CategoryList:
        if labels is None:
            raise ReasonerError(NO_VISION)
        objects, terrains = [], []
        for label in labels:
            if not isinstance(label, str) or not normalise(label):
                continue
            name = normalise(label)
            key = canonical(name)
            kind = entries()[key].kind if key else "object"
            (terrains if kind == "terrain" else objects).append(name)
        return CategoryList(objects=list(dict.fromkeys(objects)), terrains=list(dict.fromkeys(terrains)))

    def parse_goal(self, instruction: str) -> NavigationTarget:
        return goals.parse_navigation(normalise_instruction(self._text(instruction, "the instruction")))

    def assign_costs(self, categories: Sequence[str], instruction: str) -> CostAssignment:
        return costs.assign_costs(categories, self.parse_goal(instruction), self.matcher)

    def match_sim_terrain(self, description: str, image: ImageInput | None = None) -> TerrainMatch:
        return locomotion.match(self._text(description, "the scene description"))

    def decompose(self, instruction: str, skills: Sequence[SkillSpec] | None = None) -> Plan:
        allowed = [s.name for s in skills] if skills is not None else list(SKILLS)
        return decompose.decompose(instruction, allowed)
