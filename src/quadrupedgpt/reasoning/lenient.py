"""Lenient readers for the behaviour questions: bad parts fall back per parameter, never the whole answer.

LSS needs an answer for every parameter even when the LMM gets one wrong. So a missing parameter, an
unknown level name, or a contradictory answer (a level and a numeric range that disagree, a range that
spans several levels) falls back to ``medium`` for that parameter and is listed in ``fallback``;
:meth:`RangeLocation.ranges` then gives its medium or its full range. Numbers outside the table are
clipped to it, non-numbers fall back to the middle of the medium level. Each case adds a warning.
Numbers are JSON numbers only (:func:`~.parsing.finite_number`): ``"0.25"`` and ``true`` are not.

An answer in which every parameter fell back carries no information: the LMM backend counts it as a
failed attempt (asked again, then a clear error), never as a decision over the full ranges.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from typing import Any

from quadrupedgpt.behavior import NUMERIC_PARAMS, PARAM_SPECS, Gait, Level
from quadrupedgpt.errors import ConfigError
from quadrupedgpt.reasoning.models import ParamPrediction, RangeLocation
from quadrupedgpt.reasoning.parsing import finite_number

log = logging.getLogger(__name__)
_ALIASES = {spec.symbol: name for name, spec in PARAM_SPECS.items()}
_ALIASES.update({"body_height": "body_height_m", "step_frequency": "step_freq_hz",
                 "stepping_frequency": "step_freq_hz", "body_pitch": "body_pitch_rad",
                 "swing_height": "swing_height_m", "foot_swing_height": "swing_height_m",
                 "stance_width": "stance_width_m", "foot_stance_width": "stance_width_m"})


def _params_block(data: Mapping[str, Any]) -> dict[str, Any]:
    """The parameter entries, whether top level or under ``levels``/``params``, keyed by field name."""
    block: Any = data
    for key in ("levels", "params", "parameters", "values"):
        if isinstance(data.get(key), Mapping):
            block = data[key]
            break
    out: dict[str, Any] = {}
    for key, value in block.items():
        k = str(key).strip().lower().replace(" ", "_")
        k = _ALIASES.get(k, k)
        if k in PARAM_SPECS:
            out[k] = value
    return out


def _gait(data: Mapping[str, Any], warnings: list[str]) -> Gait:
    raw = data.get("gait")
    if raw is None and isinstance(data.get("levels"), Mapping):
        raw = data["levels"].get("gait")
    if raw is None:
        warnings.append("gait missing: trot")
        return Gait.TROT
    if not isinstance(raw, str):
        warnings.append(f"gait must be a name, got {type(raw).__name__}: trot")
        return Gait.TROT
    try:
        return Gait.parse(raw)
    except ConfigError:
        warnings.append(f"unknown gait {str(raw)[:30]!r}: trot")
        return Gait.TROT


def _level_of_range(name: str, value: Any) -> Level:
    """The one level a numeric ``[lo, hi]`` lies in; ConfigError when it spans several or is bad."""
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ConfigError("a range must be [low, high]")
    lo, hi = (finite_number(v) for v in value)
    if lo is None or hi is None or hi < lo:
        raise ConfigError(f"bad range {list(value)!r:.60}")
    spec = PARAM_SPECS[name]
    first, last = spec.level_of(lo), spec.level_of(hi - 1e-6 if hi > lo else hi)
    if first != last:
        raise ConfigError(f"range {lo}..{hi} spans {first.value} to {last.value}")
    return first


def _one_level(name: str, value: Any) -> Level:
    if isinstance(value, str):
        return Level.parse(value)
    if isinstance(value, Mapping):
        if "level" in value and not isinstance(value["level"], str):
            raise ConfigError(f"level must be a name, got {type(value['level']).__name__}")
        level = Level.parse(value["level"]) if "level" in value else None
        rng = value.get("range")
        if rng is None:
            if level is None:
                raise ConfigError("neither level nor range given")
            return level
        from_range = _level_of_range(name, rng)
        if level is not None and from_range != level:
            raise ConfigError(f"level {level.value} contradicts range {rng!r:.60}")
        return from_range
    if isinstance(value, (list, tuple)):
        return _level_of_range(name, value)
    raise ConfigError(f"expected a level name, got {type(value).__name__}")


def parse_range_location(data: Any) -> RangeLocation:
    """Read a located level per parameter; never raises (see the module docstring)."""
    if not isinstance(data, Mapping):
        data = {}
    warnings: list[str] = []
    block = _params_block(data)
    levels: dict[str, Level] = {}
    fallback: dict[str, str] = {}
    for name in NUMERIC_PARAMS:
        if name not in block:
            fallback[name] = "missing"
        else:
            try:
                levels[name] = _one_level(name, block[name])
                continue
            except (ConfigError, KeyError, TypeError) as exc:
                fallback[name] = str(exc)[:160] or "invalid"
        levels[name] = Level.MEDIUM
        warnings.append(f"{name}: {fallback[name]}; fell back to medium / full range")
    for w in warnings:
        log.warning("range location: %s", w)
    reason = data.get("reason", "")
    return RangeLocation(levels=levels, gait=_gait(data, warnings), fallback=fallback,
                         reason=reason[:500] if isinstance(reason, str) else "", warnings=warnings)


def parse_params(data: Any, prior: bool = False) -> ParamPrediction:
    """Read numeric parameters; never raises. Out-of-table numbers are clipped, others fall back."""
    if not isinstance(data, Mapping):
        data = {}
    warnings: list[str] = []
    block = _params_block(data)
    values: dict[str, float] = {}
    fallback: dict[str, str] = {}
    for name in NUMERIC_PARAMS:
        spec = PARAM_SPECS[name]
        lo, hi = spec.full_range
        raw = block.get(name)
        if isinstance(raw, Mapping):
            raw = raw.get("value")
        number = finite_number(raw)
        if number is None:
            fallback[name] = "missing" if name not in block else f"not a number: {str(raw)[:40]!r}"
            values[name] = round(sum(spec.level_range(Level.MEDIUM)) / 2, 6)
            warnings.append(f"{name}: {fallback[name]}; fell back to the medium midpoint")
        elif not lo <= number <= hi:
            values[name] = min(max(number, lo), hi)
            warnings.append(f"{name}={number:g} outside {lo}..{hi} {spec.unit}; clipped to {values[name]}")
        else:
            values[name] = number
    for w in warnings:
        log.warning("parameter prediction: %s", w)
    reason = data.get("reason", "")
    return ParamPrediction(values=values, gait=_gait(data, warnings), prior=prior, fallback=fallback,
                           reason=reason[:500] if isinstance(reason, str) else "", warnings=warnings)
