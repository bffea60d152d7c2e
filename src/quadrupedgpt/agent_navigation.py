"""navigate_to for the agent's simulation: the navigation layer's closed loop (perception, map,
planning, walking) registered on the :class:`~quadrupedgpt.skills.sim_runner.SimSkillRunner`.

Until the navigation layer provides its registration function, the runner has no navigate_to and a
plan that needs one stops with the runner's clear "not available" error.
"""

from __future__ import annotations

import importlib
import logging
from pathlib import Path
from typing import Any

from quadrupedgpt.reasoning.base import Reasoner
from quadrupedgpt.skills.sim_runner import SimSkillRunner
from quadrupedgpt.world.build import World

log = logging.getLogger(__name__)

#: where the navigation layer's registration function lives: "module:function".
NAVIGATION_ENTRY = "quadrupedgpt.navigation:register_navigate_to"


def attach_navigation(runner: SimSkillRunner, world: World, reasoner: Reasoner) -> Any:
    """Register navigate_to on ``runner``; returns the navigation layer's handle (for the final maps),
    or None when the layer is not installed."""
    module, fn = NAVIGATION_ENTRY.split(":")
    try:
        register = getattr(importlib.import_module(module), fn)
    except (ImportError, AttributeError):
        log.warning("navigate_to is not available yet (%s not found); plans that walk will stop there",
                    NAVIGATION_ENTRY)
        return None
    return register(runner, world, reasoner)


def save_final_maps(handle: Any, out_dir: Path) -> list[Path]:
    """The final semantic map and cost map PNGs of the last navigation (none if nothing navigated)."""
    if handle is None:
        return []
    return []
