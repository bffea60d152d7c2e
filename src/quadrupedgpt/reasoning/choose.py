"""The "Determining" question of the LSS ablation: the reasoner picks one value per parameter from a
given list of candidates, with no simulation.

``choose_values(reasoner, terrain, options)`` works with every backend through the registry
:data:`CHOOSERS` (keyed by ``reasoner.name``). The offline reasoner picks, for each parameter, the
option nearest the middle of the level it locates. The LMM backend is asked ``config.samples`` times
(prompt ``prompts/choose_values.txt``); each answer is read leniently (a number not in the list snaps
to the nearest option, a missing or non-numeric one falls back to the middle option, each with a
warning) and the samples are majority-voted per parameter (no majority: the median option); a sample
with no valid answer is dropped, and with none at all the question fails (AnswerError).
"""

from __future__ import annotations

import json
import logging
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from functools import cache
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, create_model

from quadrupedgpt.behavior import NUMERIC_PARAMS, PARAM_SPECS, BehaviorParams, Gait
from quadrupedgpt.errors import ReasonerError
from quadrupedgpt.reasoning import answers, prompts
from quadrupedgpt.reasoning.base import ImageInput
from quadrupedgpt.reasoning.lenient import _gait
from quadrupedgpt.reasoning.parsing import finite_number

log = logging.getLogger(__name__)
Options = Mapping[str, Sequence[float]]


class ValueChoice(BaseModel):
    """One chosen value per parameter (always one of its options) and a gait."""

    model_config = ConfigDict(frozen=True)

    values: dict[str, float]
    gait: Gait = Gait.TROT
    fallback: dict[str, str] = Field(default_factory=dict)
    warnings: list[str] = Field(default_factory=list)

    @property
    def params(self) -> BehaviorParams:
        return BehaviorParams(gait=self.gait, **self.values)


def _check(options: Options) -> dict[str, list[float]]:
    out = {}
    for name in NUMERIC_PARAMS:
        vals = [float(v) for v in options.get(name, ())]
        if not vals:
            raise ReasonerError(f"choose_values needs at least one option for {name}")
        out[name] = sorted(vals)
    return out


def parse_choice(data: Any, options: Options) -> ValueChoice:
    """Read an answer leniently (see the module docstring); never raises."""
    opts = _check(options)
    data = data if isinstance(data, Mapping) else {}
    values, fallback, warnings = {}, {}, []
    for name, vals in opts.items():
        number = finite_number(data.get(name))
        if number is None:
            values[name] = vals[len(vals) // 2]
            fallback[name] = "missing" if name not in data else "not a number"
            warnings.append(f"{name}: {fallback[name]}; fell back to the middle option {values[name]}")
            continue
        nearest = min(vals, key=lambda v: (abs(v - number), v))
        if abs(nearest - number) > 1e-6:
            warnings.append(f"{name}={number:g} is not an option; took the nearest, {nearest}")
        values[name] = nearest
    for w in warnings:
        log.warning("value choice: %s", w)
    return ValueChoice(values=values, gait=_gait(data, warnings), fallback=fallback, warnings=warnings)


def vote_choices(samples: Sequence[ValueChoice]) -> ValueChoice:
    """Per-parameter majority over the samples that did not fall back (no majority: the median)."""
    if not samples:
        raise ReasonerError("vote_choices needs at least one sample")
    values, fallback = {}, {}
    for name in NUMERIC_PARAMS:
        votes = [s.values[name] for s in samples if name not in s.fallback]
        if not votes:
            fallback[name] = "every sample fell back"
            votes = [samples[0].values[name]]
        counts = Counter(votes)
        best = max(counts.values())
        values[name] = (sorted(votes)[len(votes) // 2] if best == 1
                        else min(v for v, n in counts.items() if n == best))
    gaits = Counter(s.gait for s in samples)
    gait = max(gaits, key=lambda g: (gaits[g], g == Gait.TROT))
    return ValueChoice(values=values, gait=gait, fallback=fallback,
                       warnings=[w for s in samples for w in s.warnings])


def _offline(reasoner: Any, terrain: str, options: Options, image: ImageInput | None) -> ValueChoice:
    loc = reasoner.locate_ranges(terrain, image)
    opts = _check(options)
    values = {}
    for name, vals in opts.items():
        lo, hi = PARAM_SPECS[name].level_range(loc.levels[name])
        target = (lo + hi) / 2
        values[name] = min(vals, key=lambda v: (abs(v - target), v))
    return ValueChoice(values=values, gait=loc.gait)


def _lmm(reasoner: Any, terrain: str, options: Options, image: ImageInput | None) -> ValueChoice:
    from quadrupedgpt.reasoning.lmm_reasoner import _IMAGE_NOTE

    opts = _check(options)
    lines = "\n".join(f"- {n} ({PARAM_SPECS[n].symbol}, {PARAM_SPECS[n].unit}; {PARAM_SPECS[n].description}): "
                      f"{json.dumps(v)}" for n, v in opts.items())
    prompt = prompts.render("choose_values", options=lines, terrain=prompts.user_text(terrain),
                            image_note=_IMAGE_NOTE if image is not None else "")
    schema = answers.answer_schema(_choice_answer(tuple((n, tuple(v)) for n, v in opts.items())))
    return vote_choices(reasoner._samples("choose_values", lambda i: reasoner._ask(
        "choose_values", prompt, schema, lambda d: _informative(parse_choice(d, opts)), image,
        reasoner.config.temperature, i)[0]))


def _informative(choice: ValueChoice) -> ValueChoice:
    """``choice``, or InvalidAnswer when every parameter fell back (the answer carried nothing)."""
    from quadrupedgpt.reasoning.parsing import InvalidAnswer

    if len(choice.fallback) == len(NUMERIC_PARAMS):
        raise InvalidAnswer("no parameter had a usable value: " + "; ".join(
            f"{k}: {v}" for k, v in choice.fallback.items()))
    return choice


@cache
def _choice_answer(options: tuple[tuple[str, tuple[float, ...]], ...]) -> type:
    """The answer model of choose_values: one of the listed options per parameter, a gait, a reason."""
    fields: dict[str, Any] = {n: (Annotated[float, Field(allow_inf_nan=False, json_schema_extra={"enum": list(v)})],
                                  ...) for n, v in options}
    return create_model("ChoiceAnswer", __base__=answers.Answer, **fields, gait=(answers.GaitName, ...),
                        reason=(answers.Reason, ""))


CHOOSERS: dict[str, Callable[[Any, str, Options, ImageInput | None], ValueChoice]] = {
    "offline": _offline, "openai": _lmm}


def choose_values(reasoner: Any, terrain: str, options: Options, image: ImageInput | None = None) -> ValueChoice:
    """One option per parameter for the described terrain (see the module docstring)."""
    if reasoner.name not in CHOOSERS:
        raise ReasonerError(f"no choose_values for reasoner {reasoner.name!r}; known: {', '.join(CHOOSERS)}")
    return CHOOSERS[reasoner.name](reasoner, terrain, options, image)
