"""Gait switching by the terrain underfoot.

A world terrain category maps to one of the benchmark terrains (:data:`TERRAIN_FOR_CATEGORY`; stairs
and slopes become upward or downward by the ground's rise along the heading), and a
:class:`GaitSource` gives the behaviour parameters for a benchmark terrain:

* :class:`LSSGaits` (the default of :func:`quadrupedgpt.navigation.skill.register_navigate_to`): the
  LSS decision for that terrain (``adaptation.run_lss``), memoised per terrain and stored in a
  :class:`~quadrupedgpt.adaptation.DecisionCache` when a cache folder is given. A terrain not yet
  decided costs one LSS search: ~10 000 simulated control steps with halving, minutes on one core.
* :class:`PresetGaits`: the hand-tuned expert presets (instant; tests and the benchmark's default).

:class:`GaitBlender` moves the numeric parameters linearly to a new target over ``blend_s`` (the
controller's gait clock keeps running), so a switch never jumps.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import Any, Protocol

import numpy as np

from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.locomotion.presets import expert_params

log = logging.getLogger(__name__)

TERRAIN_FOR_CATEGORY: dict[str, str] = {
    "floor": "flat", "clothes": "flat", "grass": "uneven_ground", "gravel": "uneven_ground",
    "mattress": "uneven_ground", "bed": "uneven_ground", "stairs": "upward_stairs", "slope": "uphill_slope",
}
_DOWNWARD = {"upward_stairs": "downward_stairs", "uphill_slope": "downhill_slope"}
_NUMERIC = tuple(f.name for f in fields(BehaviorParams) if f.name != "gait")


def benchmark_terrain(category: str, rise_m: float = 0.0) -> str:
    """The benchmark terrain for a world category; ``rise_m`` is the ground's rise over the next
    stretch along the heading (negative: going down). Unknown categories walk as flat ground."""
    terrain = TERRAIN_FOR_CATEGORY.get(category, "flat")
    if terrain in _DOWNWARD and rise_m < -0.02:
        return _DOWNWARD[terrain]
    return terrain


class GaitSource(Protocol):
    """Behaviour parameters for a benchmark terrain name."""

    def params_for(self, terrain: str) -> BehaviorParams: ...


class PresetGaits:
    """The expert presets of ``locomotion/presets.json`` (no search)."""

    def params_for(self, terrain: str) -> BehaviorParams:
        return expert_params(terrain)


class LSSGaits:
    """LSS decisions, one search per terrain, memoised (and on disk with ``cache_dir``).

    ``decide(terrain) -> BehaviorParams`` replaces the search (tests inject a fast one); otherwise
    ``reasoner`` (default: offline) locates the ranges and a local executor with ``workers`` simulates."""

    def __init__(self, decide: Callable[[str], BehaviorParams] | None = None, cache_dir: str | None = None,
                 workers: int = 1, reasoner: Any = None) -> None:
        self._decide = decide if decide is not None else self._lss(cache_dir, workers, reasoner)
        self.decisions: dict[str, BehaviorParams] = {}

    @staticmethod
    def _lss(cache_dir: str | None, workers: int, reasoner: Any) -> Callable[[str], BehaviorParams]:
        def run(terrain: str) -> BehaviorParams:
            from quadrupedgpt.adaptation import DecisionCache, ExecutorConfig, make_executor, run_lss
            from quadrupedgpt.reasoning import make_reasoner

            cache = DecisionCache(cache_dir) if cache_dir else None
            log.info("LSS for %s (not decided yet): searching", terrain)
            who = reasoner if reasoner is not None else make_reasoner()
            return run_lss(terrain, who, make_executor(ExecutorConfig("local", workers=workers)), cache=cache).params
        return run

    def params_for(self, terrain: str) -> BehaviorParams:
        if terrain not in self.decisions:
            self.decisions[terrain] = self._decide(terrain)
        return self.decisions[terrain]


@dataclass
class GaitBlender:
    """Linear blend of the numeric parameters from the current ones to ``target`` over ``blend_s``;
    the gait (foot timing) switches at the start of a blend."""

    current: BehaviorParams
    blend_s: float = 0.6

    def __post_init__(self) -> None:
        self.target = self.current
        self._start = self.current
        self._t = self.blend_s

    def set_target(self, target: BehaviorParams) -> None:
        if target != self.target:
            self._start, self.target, self._t = self.current, target, 0.0

    def advance(self, dt_s: float) -> BehaviorParams:
        """Step the blend by ``dt_s`` and return the parameters to use now."""
        self._t = min(self._t + dt_s, self.blend_s)
        a = 1.0 if self.blend_s <= 0 else self._t / self.blend_s
        values = {n: float((1 - a) * getattr(self._start, n) + a * getattr(self.target, n)) for n in _NUMERIC}
        self.current = BehaviorParams(**values, gait=self.target.gait)
        return self.current

    @property
    def blending(self) -> bool:
        return self._t < self.blend_s


def rise_ahead(height: Callable[[np.ndarray, np.ndarray], np.ndarray], x: float, y: float, yaw: float,
               ahead_m: float = 0.6) -> float:
    """Ground height ``ahead_m`` along the heading minus the height here (m)."""
    xs = np.array([x, x + ahead_m * np.cos(yaw)])
    ys = np.array([y, y + ahead_m * np.sin(yaw)])
    h = np.asarray(height(xs, ys), float)
    return float(h[1] - h[0])
