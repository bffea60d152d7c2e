"""Gait switching by the terrain underfoot.

A world terrain category maps to one of the benchmark terrains (:data:`TERRAIN_FOR_CATEGORY`; stairs
and slopes become upward or downward by the ground's rise along the heading). Ground that is neither
stairs nor a slope but has a step of :data:`HIGH_STEP_M` to :data:`MAX_STEP_M` up or down within
:data:`STEP_LOOKAHEAD_M` ahead, or lies that high above the floor the walk started on (the top of the
bed: 0.20 m, soft), is walked as ``high_step``: its own expert preset (body 0.34 m, 2.5 Hz, a 0.18 m
swing), at most :data:`SPEED_CAP`. The uneven-ground preset's 0.13 m swing stalls at the bed's edge;
on a climb-only test (the Go2 walked at the bed from 0.5-0.9 m before it at 0.35 m/s on its own senses,
starts jittered) the preset climbed 12 of 12 and stepped down 6 of 6, a 0.21 m swing at body 0.30 m
climbed 4 of 6, and the switch from the flat preset made 0.45 m before the edge 4 of 6 against 6 of 6
made 0.85 m before it: hence the long lookahead. A :class:`GaitSource` gives the behaviour parameters
for a benchmark terrain:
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
HIGH_STEP_M = 0.12          # a step at least this high (m) is walked as high_step ...
MAX_STEP_M = 0.30           # ... up to this high; a taller rise is an obstacle (a wall, furniture)
STEP_LOOKAHEAD_M = 1.0      # seen this far ahead, so that the gait has switched before the edge
STEP_BEHIND_M = 0.5         # and kept until the step is this far behind the base (hind legs down)
#: speed caps (forward m/s, yaw rad/s) while walking a terrain: a climb at full speed, or a turn on
#: the step, tips the Go2 over backwards
SPEED_CAP: dict[str, tuple[float, float]] = {"high_step": (0.35, 0.3)}
#: terrains without a benchmark terrain of their own to search on: LSSGaits gives their expert preset
PRESET_ONLY = frozenset({"high_step"})
_NUMERIC = tuple(f.name for f in fields(BehaviorParams) if f.name != "gait")


def benchmark_terrain(category: str, rise_m: float = 0.0, raised_m: float = 0.0,
                      step_m: float | None = None) -> str:
    """The benchmark terrain for a world category; ``rise_m`` is the ground's rise over the next
    stretch along the heading (negative: going down), ``raised_m`` the ground's height here above the
    floor, ``step_m`` the rise within ``STEP_LOOKAHEAD_M`` (default ``rise_m``). Unknown categories
    walk as flat ground; a step of ``HIGH_STEP_M`` to ``MAX_STEP_M`` up or down ahead, or ground raised
    ``HIGH_STEP_M`` or more, as ``high_step`` (but stairs and slopes as themselves)."""
    terrain = TERRAIN_FOR_CATEGORY.get(category, "flat")
    if terrain in _DOWNWARD:
        return _DOWNWARD[terrain] if rise_m < -0.02 else terrain
    step = rise_m if step_m is None else step_m
    if HIGH_STEP_M <= abs(step) <= MAX_STEP_M or raised_m >= HIGH_STEP_M:
        return "high_step"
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
    ``reasoner`` (default: offline) locates the ranges and the ``executor`` (``local`` processes, ``workers``
    of them, or ``ray``, a cluster at ``ray_address``) simulates."""

    def __init__(self, decide: Callable[[str], BehaviorParams] | None = None, cache_dir: str | None = None,
                 workers: int = 1, reasoner: Any = None, executor: str = "local",
                 ray_address: str | None = None) -> None:
        self._decide = decide if decide is not None else self._lss(cache_dir, workers, reasoner, executor,
                                                                   ray_address)
        self.decisions: dict[str, BehaviorParams] = {}

    @staticmethod
    def _lss(cache_dir: str | None, workers: int, reasoner: Any, executor: str,
             ray_address: str | None) -> Callable[[str], BehaviorParams]:
        from quadrupedgpt.adaptation import DecisionCache, ExecutorConfig, make_executor

        config = ExecutorConfig(executor, workers=workers, ray_address=ray_address)   # checked here, not mid-walk
        pool: list[Any] = []

        def run(terrain: str) -> BehaviorParams:
            from quadrupedgpt.adaptation import run_lss
            from quadrupedgpt.reasoning import make_reasoner

            if not pool:
                pool.append(make_executor(config))
            cache = DecisionCache(cache_dir) if cache_dir else None
            log.info("LSS for %s (not decided yet): searching on the %s executor", terrain, executor)
            who = reasoner if reasoner is not None else make_reasoner()
            return run_lss(terrain, who, pool[0], cache=cache).params
        return run

    def params_for(self, terrain: str) -> BehaviorParams:
        if terrain in PRESET_ONLY:
            return expert_params(terrain)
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
    """Ground height ``ahead_m`` along the heading minus the height here (m) (NaN-free: unknown
    ground reads as no rise)."""
    xs = np.array([x, x + ahead_m * np.cos(yaw)])
    ys = np.array([y, y + ahead_m * np.sin(yaw)])
    h = np.asarray(height(xs, ys), float)
    rise = float(h[1] - h[0])
    return rise if np.isfinite(rise) else 0.0
