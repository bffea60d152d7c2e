"""Behaviour presets: the hand-tuned expert parameters per terrain (``presets.json``) and the FIXED
baseline (every parameter at the middle of its range)."""

from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources

from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.errors import ConfigError


@lru_cache(maxsize=1)
def _expert_table() -> dict[str, dict]:
    text = (resources.files("quadrupedgpt.locomotion") / "presets.json").read_text()
    return {k: v for k, v in json.loads(text).items() if not k.startswith("_")}


def expert_params(terrain: str) -> BehaviorParams:
    table = _expert_table()
    if terrain not in table:
        raise ConfigError(f"no expert preset for terrain {terrain!r}; presets exist for: {', '.join(table)}")
    return BehaviorParams.from_dict(table[terrain])


PRESET_NAMES = ("expert", "fixed", "default")


def resolve_params(spec: str | None, terrain: str) -> BehaviorParams:
    """``spec``: a preset name (expert, fixed, default) or a JSON object of parameters."""
    if spec is None or spec == "expert":
        return expert_params(terrain)
    if spec == "fixed":
        return BehaviorParams.midpoint()
    if spec == "default":
        return BehaviorParams()
    if spec.lstrip().startswith("{"):
        if len(spec) > 10_000:
            raise ConfigError(f"--params is {len(spec)} characters long; a parameter object is far shorter")
        try:
            data = json.loads(spec)
        except (ValueError, RecursionError) as exc:   # JSONDecodeError, too deep, too many digits
            raise ConfigError(f"--params is not valid JSON: {str(exc)[:120]}") from None
        return BehaviorParams.from_dict(data)
    raise ConfigError(f"unknown parameter preset {spec[:60]!r}; allowed: {', '.join(PRESET_NAMES)} or a JSON object")
