"""The compared methods: what parameter set(s) each one gives for a terrain.

| method | parameters |
|---|---|
| fixed | every parameter at the middle of its full range (the paper's real-world FIXED baseline) |
| random | ten uniformly random sets (trot), metrics averaged over them; it *stands in* for the paper's ten human tuners ("Manual"), it is not people |
| expert | the shipped hand-tuned preset (``locomotion/presets.json``) |
| auto | the reasoner's numeric answer, samples averaged |
| auto_prior | the same with the parameter explanations and examples of the "prior" prompt |
| auto_lss | the LSS winner |
| auto_lss_grid | the LSS winner before edge search: the located grid's own winner (the paper's LSS) |

Ablation (paper Fig. "ablation"): ``sampling`` is LSS; ``determining`` lets the reasoner pick among
the five level midpoints of each parameter, ``determining_range`` among the five quintile points of
the range it located; neither simulates.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.adaptation.lss import LSSDecision
from quadrupedgpt.adaptation.sampling import level_midpoints, quintile_points
from quadrupedgpt.behavior import NUMERIC_PARAMS, PARAM_SPECS, BehaviorParams, Gait
from quadrupedgpt.errors import ConfigError
from quadrupedgpt.locomotion.presets import expert_params
from quadrupedgpt.reasoning import Reasoner
from quadrupedgpt.reasoning.choose import choose_values


@dataclass
class MethodContext:
    """What a method may use. ``lss`` makes (or fetches) the LSS decision when a method needs it."""

    terrain: str
    description: str
    reasoner: Reasoner
    lss: Callable[[], LSSDecision]
    random_sets: int = 10
    random_seed: int = 0
    _memo: dict[str, list[BehaviorParams]] = field(default_factory=dict)


def random_params(n: int, seed: int) -> list[BehaviorParams]:
    """``n`` parameter sets drawn uniformly from the full range table, trot gait."""
    rng = np.random.default_rng(seed)
    return [BehaviorParams(gait=Gait.TROT, **{name: round(float(rng.uniform(*PARAM_SPECS[name].full_range)), 4)
                                              for name in NUMERIC_PARAMS}) for _ in range(n)]


def _determining(ctx: MethodContext) -> list[BehaviorParams]:
    options = {name: level_midpoints(name) for name in NUMERIC_PARAMS}
    return [choose_values(ctx.reasoner, ctx.description, options).params]


def _determining_range(ctx: MethodContext) -> list[BehaviorParams]:
    loc = ctx.reasoner.locate_ranges(ctx.description)
    options = {name: quintile_points(*rng) for name, rng in loc.ranges("full").items()}
    choice = choose_values(ctx.reasoner, ctx.description, options)
    return [choice.params.replace(gait=loc.gait)]


METHODS: dict[str, Callable[[MethodContext], list[BehaviorParams]]] = {
    "fixed": lambda ctx: [BehaviorParams.midpoint()],
    "random": lambda ctx: random_params(ctx.random_sets, ctx.random_seed),
    "expert": lambda ctx: [expert_params(ctx.terrain)],
    "auto": lambda ctx: [ctx.reasoner.predict_params(ctx.description).params],
    "auto_prior": lambda ctx: [ctx.reasoner.predict_params(ctx.description, prior=True).params],
    "auto_lss": lambda ctx: [ctx.lss().params],
    "auto_lss_grid": lambda ctx: [BehaviorParams.from_dict(ctx.lss().grid_winner or ctx.lss().winner)],
    "determining": _determining,
    "determining_range": _determining_range,
}
LABELS = {"fixed": "Fixed", "random": "Random (stand-in for Manual)", "expert": "Expert", "auto": "Auto",
          "auto_prior": "Auto+prior", "auto_lss": "Auto+LSS",
          "auto_lss_grid": "Auto+LSS, located ranges only", "determining": "Determining",
          "determining_range": "Determining (selected range)"}
TABLE_METHODS = ("fixed", "random", "expert", "auto", "auto_prior", "auto_lss_grid", "auto_lss")
ABLATION_METHODS = {"sampling": "auto_lss", "determining": "determining", "determining_range": "determining_range"}


def method_params(name: str, ctx: MethodContext) -> list[BehaviorParams]:
    """The parameter set(s) of method ``name`` (memoised in the context)."""
    if name not in METHODS:
        raise ConfigError(f"unknown method {name!r}; allowed: {', '.join(METHODS)}")
    if name not in ctx._memo:
        ctx._memo[name] = METHODS[name](ctx)
    return ctx._memo[name]
