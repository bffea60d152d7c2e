"""Model variants: the project's Go2 with one of its deliberate deviations from the official model
undone, for the ablations that measure why each deviation is there (``docs/locomotion.md``, "The model
against the official one"; ``quadrupedgpt bench model``).

A model is named ``<source>[:<variant>,...]``: ``own``, ``menagerie``, ``own:official-foot-solimp``.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.robot.base import LEGS

OFFICIAL_FOOT_SOLIMP = (0.015, 1.0, 0.031, 0.5, 2.0)
OFFICIAL_JOINT_DAMPING = 2.0


def _foot_solimp(spec: mujoco.MjSpec) -> None:
    for g in spec.geoms:
        if g.name in LEGS:
            g.solimp = list(OFFICIAL_FOOT_SOLIMP)


def _damping(spec: mujoco.MjSpec) -> None:
    for j in spec.joints:
        if j.name.endswith("_joint"):
            j.damping = [OFFICIAL_JOINT_DAMPING, 0.0, 0.0]


def _timestep_5ms(spec: mujoco.MjSpec) -> None:
    spec.option.timestep = 0.005


VARIANTS: dict[str, Callable[[mujoco.MjSpec], None]] = {
    "official-foot-solimp": _foot_solimp,     # the feet's soft contact: solimp 0.015 1 0.031
    "official-damping": _damping,             # joint damping 2 N m s/rad
    "timestep-5ms": _timestep_5ms,            # one 5 ms physics step per control step
}


def parse_model(name: str) -> tuple[str, tuple[str, ...]]:
    """``"own:official-damping"`` -> ``("own", ("official-damping",))``; a ConfigError for unknown parts."""
    if not isinstance(name, str) or not name:
        raise ConfigError(f"a model name must be a non-empty string, got {name!r}")
    source, _, rest = name.partition(":")
    if source not in ("own", "menagerie"):
        raise ConfigError(f"unknown model source {source!r}; allowed: own, menagerie")
    variants = tuple(v for v in rest.split(",") if v) if rest else ()
    unknown = [v for v in variants if v not in VARIANTS]
    if unknown:
        raise ConfigError(f"unknown model variant(s) {unknown}; allowed: {', '.join(VARIANTS)}")
    return source, variants
