"""The LMM backend: the paper's questions asked of an OpenAI-compatible chat endpoint.

Each question renders its prompt (``prompts/*.txt``), sends it with the answer's JSON schema and an
optional image, and validates the answer. An invalid answer is sent back with the validation error
and asked again (``max_attempts`` in all); then :class:`AnswerError` says what was wrong. The two
behaviour questions never fail on content: bad parameters fall back one by one (see
:mod:`~quadrupedgpt.reasoning.lenient`), and they are sampled ``samples`` times and aggregated
(majority vote for ranges, mean for numbers).
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from quadrupedgpt.errors import ReasonerError
from quadrupedgpt.reasoning import prompts, schemas
from quadrupedgpt.reasoning.aggregation import average_params, majority_vote
from quadrupedgpt.reasoning.base import ImageInput, ReasonerConfig
from quadrupedgpt.reasoning.cache import ResponseCache, cache_key
from quadrupedgpt.reasoning.client import ChatClient, OpenAIChatClient
from quadrupedgpt.reasoning.images import encode_image
from quadrupedgpt.reasoning.lenient import parse_params, parse_range_location
from quadrupedgpt.reasoning.models import (
    SIM_TERRAINS,
    CategoryList,
    CostAssignment,
    NavigationTarget,
    ParamPrediction,
    Plan,
    RangeLocation,
    TerrainMatch,
)
from quadrupedgpt.reasoning.parsing import (
    InvalidAnswer,
    extract_json,
    parse_categories,
    parse_costs,
    parse_plan,
    parse_target,
    parse_terrain,
)
from quadrupedgpt.reasoning.screening import screen_instruction
from quadrupedgpt.skills.registry import SKILLS, SkillSpec

log = logging.getLogger(__name__)
T = TypeVar("T")
L = TypeVar("L", RangeLocation, ParamPrediction)
_IMAGE_NOTE = "An image from the robot's front camera is attached."


class AnswerError(ReasonerError):
    """No valid answer after every attempt; ``attempts`` holds each attempt's validation error."""

    def __init__(self, message: str, attempts: list[str]) -> None:
        super().__init__(message)
        self.attempts = attempts


class LMMReasoner:
    """:class:`~quadrupedgpt.reasoning.base.Reasoner` backed by an LMM endpoint."""

    name = "openai"

    def __init__(self, config: ReasonerConfig | None = None, client: ChatClient | None = None) -> None:
        self.config = config or ReasonerConfig(backend="openai")
        self.client = client or OpenAIChatClient(self.config)
        self.cache = ResponseCache(self.config.cache_dir) if self.config.cache_dir else None

    # -- transport ------------------------------------------------------------------------------
    def _messages(self, prompt: str, image: ImageInput | None) -> tuple[list[dict[str, Any]], str | None]:
        system = {"role": "system", "content": prompts.render("system")}
        if image is None:
            return [system, {"role": "user", "content": prompt}], None
        url, digest = encode_image(image, self.config.image_max_side)
        content = [{"type": "text", "text": prompt}, {"type": "image_url", "image_url": {"url": url}}]
        return [system, {"role": "user", "content": content}], digest

    def _complete(self, messages: list[dict[str, Any]], digest: str | None, schema: dict[str, Any],
                  name: str, temperature: float, sample: int) -> str:
        key = None
        if self.cache is not None:
            hashed = json.loads(json.dumps(messages))
            if digest is not None:
                hashed[1]["content"][1]["image_url"]["url"] = f"sha256:{digest}"
            key = cache_key(self.config.model, {"messages": hashed, "schema": schema,
                                                "temperature": temperature}, sample)
            hit = self.cache.get(key)
            if hit is not None:
                return hit
        content = self.client.complete(messages, schema, name, temperature, seed=sample)
        if key is not None:
            self.cache.put(key, content)
        return content

    def _ask(self, name: str, prompt: str, schema: dict[str, Any], parse: Callable[[dict[str, Any]], T],
             image: ImageInput | None = None, temperature: float = 0.0, sample: int = 0) -> tuple[T, list[str]]:
        """A validated answer and the errors of the attempts before it; AnswerError when none."""
        messages, digest = self._messages(prompt, image)
        errors: list[str] = []
        for attempt in range(self.config.max_attempts):
            content: str | None = None
            try:
                content = self._complete(messages, digest, schema, name, temperature, sample)
                return parse(extract_json(content)), errors
            except InvalidAnswer as exc:
                errors.append(str(exc))
                log.info("%s: attempt %d invalid: %s", name, attempt + 1, exc)
                if content is not None and attempt + 1 < self.config.max_attempts:
                    messages = messages + [
                        {"role": "assistant", "content": content[:4000]},
                        {"role": "user", "content": f"That answer was invalid: {exc}. Reply again with "
                                                    "only the corrected JSON object."}]
        raise AnswerError(f"{name}: no valid answer in {self.config.max_attempts} attempts; "
                          f"last error: {errors[-1]}", errors)

    def _lenient(self, name: str, prompt: str, schema: dict[str, Any], parse: Callable[[Any], L],
                 image: ImageInput | None, sample: int) -> L:
        """Ask again while parameters fall back; keep the answer with the fewest fallbacks."""
        seen: list[L] = []

        def strict(data: dict[str, Any]) -> L:
            value = parse(data)
            seen.append(value)
            if value.fallback:
                raise InvalidAnswer("; ".join(f"{k}: {v}" for k, v in value.fallback.items()))
            return value

        try:
            return self._ask(name, prompt, schema, strict, image, self.config.temperature, sample)[0]
        except AnswerError as exc:
            if seen:
                return min(seen, key=lambda v: len(v.fallback))
            log.warning("%s sample %d: %s; every parameter falls back", name, sample, exc)
            return parse({})

    # -- questions ------------------------------------------------------------------------------
    def locate_ranges(self, terrain: str, image: ImageInput | None = None) -> RangeLocation:
        prompt = prompts.render("locate_ranges", param_table=prompts.param_table(),
                                terrain=prompts.user_text(terrain), image_note=_IMAGE_NOTE if image is not None else "")
        samples = [self._lenient("locate_ranges", prompt, schemas.ranges_schema(), parse_range_location,
                                 image, i) for i in range(self.config.samples)]
        return majority_vote(samples)

    def predict_params(self, terrain: str, image: ImageInput | None = None,
                       prior: bool = False) -> ParamPrediction:
        name = "predict_params_prior" if prior else "predict_params"
        prompt = prompts.render(name, param_table=prompts.param_table(), param_ranges=prompts.param_ranges(),
                                terrain=prompts.user_text(terrain), image_note=_IMAGE_NOTE if image is not None else "")
        samples = [self._lenient(name, prompt, schemas.params_schema(), lambda d: parse_params(d, prior),
                                 image, i) for i in range(self.config.samples)]
        return average_params(samples)

    def list_categories(self, image: ImageInput | None = None,
                        labels: Sequence[str] | None = None) -> CategoryList:
        if image is None and labels is None:
            raise ReasonerError("list_categories needs an image (or the labels of simulated perception)")
        hint = ("Simulated perception reports these labels; keep the ones you can see: "
                + prompts.user_text(", ".join(map(str, labels)), 500)) if labels else ""
        prompt = prompts.render("list_categories", label_hint=hint)
        return self._ask("list_categories", prompt, schemas.categories_schema(), parse_categories, image)[0]

    def assign_costs(self, categories: Sequence[str], instruction: str) -> CostAssignment:
        cats = [str(c) for c in categories]
        prompt = prompts.render("assign_costs", categories=json.dumps(cats),
                                instruction=prompts.user_text(instruction))
        return self._ask("assign_costs", prompt, schemas.costs_schema(), lambda d: parse_costs(d, cats))[0]

    def parse_goal(self, instruction: str) -> NavigationTarget:
        prompt = prompts.render("parse_goal", instruction=prompts.user_text(instruction))
        return self._ask("parse_goal", prompt, schemas.goal_schema(), parse_target)[0]

    def match_sim_terrain(self, description: str, image: ImageInput | None = None) -> TerrainMatch:
        prompt = prompts.render("match_sim_terrain", terrains=", ".join(SIM_TERRAINS),
                                description=prompts.user_text(description),
                                image_note=_IMAGE_NOTE if image is not None else "")
        return self._ask("match_sim_terrain", prompt, schemas.terrain_schema(), parse_terrain, image)[0]

    def decompose(self, instruction: str, skills: Sequence[SkillSpec] | None = None) -> Plan:
        allowed = list(skills) if skills is not None else list(SKILLS.values())
        names = {s.name for s in allowed}
        refusal = screen_instruction(instruction)
        if refusal:
            return Plan(refusal=refusal)

        def parse(data: dict[str, Any]) -> Plan:
            plan = parse_plan(data)
            bad = [c.name for c in plan.skills if c.name not in names]
            if bad:
                raise InvalidAnswer(f"skills {bad} are not available here; use only {sorted(names)}")
            return plan

        prompt = prompts.render("decompose", skills=prompts.skill_list(allowed),
                                instruction=prompts.user_text(instruction))
        plan, errors = self._ask("decompose", prompt, schemas.plan_schema(allowed), parse)
        return plan.model_copy(update={"warnings": [f"rejected answer: {e}" for e in errors]})
