"""The LMM backend: the paper's questions asked of an OpenAI-compatible chat endpoint.

Each question renders its prompt (``prompts/*.txt``), sends it with the answer's JSON schema, a
``max_tokens`` bound (:data:`MAX_TOKENS`) and an optional image, and validates the answer. An invalid
answer is sent back with the validation error and asked again (``max_attempts`` in all); then
:class:`AnswerError` says what was wrong. One wall-clock budget (``ReasonerConfig.budget_s``) covers
every attempt of a question and every HTTP retry inside them.

The two behaviour questions read bad parameters one by one (see :mod:`~quadrupedgpt.reasoning.lenient`)
and ask again while any falls back, keeping the answer with the fewest fallbacks; an answer in which
every parameter fell back carries nothing and is never kept. They are sampled ``samples`` times and
aggregated (majority vote for ranges, mean for numbers); a sample with no valid answer is dropped,
and when no sample has one the question fails (AnswerError).

Every attempt (raw answer, error, seconds) is kept in :attr:`LMMReasoner.attempts` until
:meth:`LMMReasoner.drain_attempts` hands them to the trace. Cached answers are keyed by the endpoint,
the model, the structured-output mode and the whole prompt.
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from quadrupedgpt.behavior import NUMERIC_PARAMS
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
#: answer length bound per question (tokens); ReasonerConfig.max_tokens overrides them all
MAX_TOKENS = {"locate_ranges": 300, "predict_params": 300, "predict_params_prior": 300, "list_categories": 400,
              "assign_costs": 400, "parse_goal": 250, "match_sim_terrain": 200, "decompose": 400,
              "choose_values": 300}
MAX_RAW_CHARS = 2000        # raw answer kept per attempt in the trace
#: an invalid answer is quoted back in the re-ask up to this many characters: enough to show what was
#: wrong, short enough that a server re-reads little (an answer cut at max_tokens is thousands)
MAX_ECHO_CHARS = 600


def _echo(content: str) -> str:
    """An invalid answer as quoted back in the re-ask: whole, or its first MAX_ECHO_CHARS and a mark."""
    return content if len(content) <= MAX_ECHO_CHARS else content[:MAX_ECHO_CHARS] + " [...cut]"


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
        self.attempts: list[dict[str, Any]] = []
        self._deadline: float | None = None

    def drain_attempts(self) -> list[dict[str, Any]]:
        """The attempts recorded since the last call (question, raw answer, error, seconds), cleared."""
        out, self.attempts = self.attempts, []
        return out

    def preflight(self) -> str:
        """A cheap check that the endpoint answers (models list or a one-token completion)."""
        check = getattr(self.client, "preflight", None)
        return check() if check is not None else "no preflight for this client"

    def _question_deadline(self) -> tuple[float, bool]:
        """The current question's deadline, and whether this call opened it (questions may nest:
        locate_ranges asks ``samples`` answers under one budget)."""
        if self._deadline is not None:
            return self._deadline, False
        self._deadline = time.monotonic() + self.config.budget_s
        return self._deadline, True

    # -- transport ------------------------------------------------------------------------------
    def _messages(self, prompt: str, image: ImageInput | None) -> tuple[list[dict[str, Any]], str | None]:
        system = {"role": "system", "content": prompts.render("system")}
        if image is None:
            return [system, {"role": "user", "content": prompt}], None
        url, digest = encode_image(image, self.config.image_max_side)
        content = [{"type": "text", "text": prompt}, {"type": "image_url", "image_url": {"url": url}}]
        return [system, {"role": "user", "content": content}], digest

    def _complete(self, messages: list[dict[str, Any]], digest: str | None, schema: dict[str, Any],
                  name: str, temperature: float, sample: int, deadline: float) -> str:
        key = None
        max_tokens = self.config.max_tokens or MAX_TOKENS.get(name, 500)
        if self.cache is not None:
            hashed = json.loads(json.dumps(messages))
            if digest is not None:
                hashed[1]["content"][1]["image_url"]["url"] = f"sha256:{digest}"
            endpoint = getattr(self.client, "endpoint", type(self.client).__name__)
            key = cache_key(self.config.model, {"endpoint": endpoint, "mode": getattr(self.client, "mode", None),
                                                "messages": hashed, "schema": schema, "temperature": temperature,
                                                "max_tokens": max_tokens}, sample)
            hit = self.cache.get(key)
            if hit is not None:
                return hit
        content = self.client.complete(messages, schema, name, temperature, seed=sample, max_tokens=max_tokens,
                                       deadline=deadline)
        if key is not None:
            self.cache.put(key, content)
        return content

    def _ask(self, name: str, prompt: str, schema: dict[str, Any], parse: Callable[[dict[str, Any]], T],
             image: ImageInput | None = None, temperature: float = 0.0, sample: int = 0) -> tuple[T, list[str]]:
        """A validated answer and the errors of the attempts before it; AnswerError when none."""
        messages, digest = self._messages(prompt, image)
        errors: list[str] = []
        deadline, opened = self._question_deadline()
        try:
            for attempt in range(self.config.max_attempts):
                content: str | None = None
                t0 = time.monotonic()
                record: dict[str, Any] = {"question": name, "sample": sample, "attempt": attempt + 1}
                self.attempts.append(record)
                try:
                    content = self._complete(messages, digest, schema, name, temperature, sample, deadline)
                    record["raw"] = content[:MAX_RAW_CHARS]
                    value = parse(extract_json(content))
                    record["ok"] = True
                    return value, errors
                except InvalidAnswer as exc:
                    content = content if content is not None else exc.answer
                    if content is not None:
                        record.setdefault("raw", content[:MAX_RAW_CHARS])
                    errors.append(str(exc))
                    record["error"] = str(exc)[:300]
                    log.info("%s: attempt %d invalid: %s", name, attempt + 1, exc)
                    if content is not None and attempt + 1 < self.config.max_attempts:
                        messages = messages + [
                            {"role": "assistant", "content": _echo(content)},
                            {"role": "user", "content": f"That answer was invalid: {exc}. Reply again with "
                                                        "only the corrected JSON object."}]
                except ReasonerError as exc:
                    record["error"] = f"{type(exc).__name__}: {str(exc)[:300]}"
                    raise
                finally:
                    record["seconds"] = round(time.monotonic() - t0, 3)
            raise AnswerError(f"{name}: no valid answer in {self.config.max_attempts} attempts; "
                              f"last error: {errors[-1]}", errors)
        finally:
            if opened:
                self._deadline = None

    def _lenient(self, name: str, prompt: str, schema: dict[str, Any], parse: Callable[[Any], L],
                 image: ImageInput | None, sample: int) -> L:
        """Ask again while parameters fall back; keep the answer with the fewest fallbacks. An answer in
        which every parameter fell back is no answer: AnswerError when no attempt gave more."""
        seen: list[L] = []

        def strict(data: dict[str, Any]) -> L:
            value = parse(data)
            if len(value.fallback) < len(NUMERIC_PARAMS):
                seen.append(value)
            if value.fallback:
                raise InvalidAnswer("; ".join(f"{k}: {v}" for k, v in value.fallback.items())[:600])
            return value

        try:
            return self._ask(name, prompt, schema, strict, image, self.config.temperature, sample)[0]
        except AnswerError:
            if seen:
                return min(seen, key=lambda v: len(v.fallback))
            raise

    def _samples(self, name: str, ask: Callable[[int], L]) -> list[L]:
        """``config.samples`` answers under one budget; samples without an answer are dropped (logged);
        AnswerError when none has one."""
        _, opened = self._question_deadline()
        try:
            got: list[L] = []
            last: AnswerError | None = None
            for i in range(self.config.samples):
                try:
                    got.append(ask(i))
                except AnswerError as exc:
                    log.warning("%s sample %d has no valid answer: %s", name, i, exc)
                    last = exc
            if not got:
                assert last is not None
                raise AnswerError(f"{name}: no sample gave a usable answer ({self.config.samples} samples x "
                                  f"{self.config.max_attempts} attempts); last: {last}", last.attempts)
            return got
        finally:
            if opened:
                self._deadline = None

    # -- questions ------------------------------------------------------------------------------
    def locate_ranges(self, terrain: str, image: ImageInput | None = None) -> RangeLocation:
        prompt = prompts.render("locate_ranges", param_table=prompts.param_table(),
                                terrain=prompts.user_text(terrain), image_note=_IMAGE_NOTE if image is not None else "")
        schema = schemas.ranges_schema()
        return majority_vote(self._samples("locate_ranges", lambda i: self._lenient(
            "locate_ranges", prompt, schema, parse_range_location, image, i)))

    def predict_params(self, terrain: str, image: ImageInput | None = None,
                       prior: bool = False) -> ParamPrediction:
        name = "predict_params_prior" if prior else "predict_params"
        prompt = prompts.render(name, param_table=prompts.param_table(), param_ranges=prompts.param_ranges(),
                                terrain=prompts.user_text(terrain), image_note=_IMAGE_NOTE if image is not None else "")
        schema = schemas.params_schema()
        return average_params(self._samples(name, lambda i: self._lenient(
            name, prompt, schema, lambda d: parse_params(d, prior), image, i)))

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
