"""navigate_to for the agent's simulation: the navigation layer's closed loop (head camera, open-vocabulary
masks, instance map, cost map, fast marching, gait switching, MPC walking; ``quadrupedgpt.navigation``)
registered on the :class:`~quadrupedgpt.skills.sim_runner.SimSkillRunner`, keeping each run's result so
that the final semantic and cost maps can be drawn.

The skill calls ``navigation.navigate`` as the navigation layer's own ``register_navigate_to`` does,
with the agent's (recording) reasoner, and remembers the :class:`NavResult`.
"""

from __future__ import annotations

import importlib.util
import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.reasoning.base import Reasoner
from quadrupedgpt.skills.registry import SkillCall
from quadrupedgpt.skills.runner import Outcome
from quadrupedgpt.skills.sim_runner import SimSkillRunner
from quadrupedgpt.world.build import World

log = logging.getLogger(__name__)

GAITS = ("presets", "lss")


@dataclass
class NavigationHandle:
    """What navigate_to runs have produced in this session (``results``: one NavResult per call)."""

    world: World
    results: list[Any] = field(default_factory=list)

    @property
    def last(self) -> Any:
        return self.results[-1] if self.results else None


@dataclass(frozen=True)
class NavigationOptions:
    """How navigate_to perceives and walks. ``gaits``: ``presets`` (the expert presets per terrain,
    instant) or ``lss`` (one LSS search per terrain kind met, on ``lss_executor`` — ``local`` processes
    or ``ray``, a cluster at ``ray_address`` — cached in ``lss_cache_dir``). ``segmenter``: a name in
    ``perception.segmenter.SEGMENTERS`` (``oracle`` in simulation, ``clipseg`` for real images)."""

    gaits: str = "presets"
    segmenter: str = "oracle"
    lss_executor: str = "local"
    ray_address: str | None = None
    lss_workers: int = 0
    lss_cache_dir: str | None = None
    nav_config: Any = None            # a navigation.NavConfig (timeouts, rates); None: its defaults

    def __post_init__(self) -> None:
        if self.gaits not in GAITS:
            raise ConfigError(f"unknown gait source {self.gaits!r}; allowed: {', '.join(GAITS)}")


def _gait_source(options: NavigationOptions, reasoner: Reasoner) -> Any:
    from quadrupedgpt.navigation import LSSGaits, PresetGaits

    if options.gaits == "presets":
        return PresetGaits()
    from quadrupedgpt.adaptation import DecisionCache, ExecutorConfig, make_executor, run_lss

    executor = make_executor(ExecutorConfig(options.lss_executor, workers=options.lss_workers,
                                            ray_address=options.ray_address))
    cache = DecisionCache(options.lss_cache_dir) if options.lss_cache_dir else None

    def decide(terrain: str) -> Any:
        log.info("LSS for %s on the %s executor", terrain, options.lss_executor)
        return run_lss(terrain, reasoner, executor, cache=cache).params
    return LSSGaits(decide=decide)


def attach_navigation(runner: SimSkillRunner, world: World, reasoner: Reasoner,
                      options: NavigationOptions = NavigationOptions()) -> NavigationHandle | None:
    """Register navigate_to on ``runner`` (the runner's sim must hold ``world``); every reasoner
    question it asks (goal, costs, LSS ranges) goes to ``reasoner``. None (and a warning) when the
    navigation layer is not installed."""
    if importlib.util.find_spec("quadrupedgpt.navigation") is None:
        log.warning("the navigation layer (quadrupedgpt.navigation) is not installed: no navigate_to; "
                    "plans that walk stop there")
        return None
    from quadrupedgpt.navigation import HeightMap, NavConfig, navigate
    from quadrupedgpt.perception.segmenter import make_segmenter

    segmenter = make_segmenter(options.segmenter)
    check = getattr(segmenter, "check", None)      # set-up errors (missing weights) before anything moves
    if check is not None:
        check()
    source = _gait_source(options, reasoner)
    heights = HeightMap.from_world(world)
    handle = NavigationHandle(world)
    nav_config = options.nav_config if options.nav_config is not None else NavConfig()

    def navigate_to(run: SimSkillRunner, call: SkillCall) -> Outcome:
        result = navigate(run, world, str(call.args["instruction"]), reasoner, segmenter, source, nav_config,
                          "costmap", heights)
        handle.results.append(result)
        o = result.outcome
        data = {**result.summary(), "trajectory": result.monitor.track.trajectory[::10]}
        return Outcome(o.ok, "" if o.ok else f"{o.ending.value}: {o.reason}", data)

    runner.register("navigate_to", navigate_to)
    return handle


def save_final_maps(handle: NavigationHandle | None, out_dir: Path) -> list[Path]:
    """The last navigation's semantic map and cost map with its final path, as PNGs (none if nothing
    was navigated)."""
    if handle is None or handle.last is None:
        return []
    from quadrupedgpt.mapping.pictures import save_map_figure

    result = handle.last
    step = result.outcome.last_step
    cost = step.cost_map.cost if step is not None and step.cost_map is not None else None
    path_rc = step.plan.path_rc if step is not None and step.plan is not None else None
    track = result.monitor.track.trajectory
    geometry = result.loop.mapper.map.geometry
    if track:
        import numpy as np

        path_rc = geometry.world_to_rc(np.asarray(track, float)[:, 1:3])   # where the robot walked (t, x, y)
    from quadrupedgpt.outputs import atomic_path

    title = f"{handle.world.name}: '{result.task.instruction}' ({result.outcome.ending.value})"
    out = Path(out_dir)
    for name, layer in (("semantic_map.png", None), ("cost_map.png", cost)):
        with atomic_path(out / name) as tmp:
            save_map_figure(tmp, result.loop.mapper.map, layer, path_rc, title=title)
    return [out / "semantic_map.png", out / "cost_map.png"]
