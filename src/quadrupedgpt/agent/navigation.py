"""The agent's navigate_to: the navigation layer's one skill (:func:`~quadrupedgpt.navigation.skill.
register_navigate_to`) on the session's :class:`~quadrupedgpt.skills.sim_runner.SimSkillRunner`, with the
agent's (recording) reasoner, the segmenter and gait source the options name, the walk's events going
to the trace, and the run's one map (:class:`~quadrupedgpt.navigation.session.RunMap`) kept so that it
can be drawn at the end.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.navigation import LSSGaits, NavConfig, PresetGaits, RunMap, register_navigate_to
from quadrupedgpt.perception.segmenter import make_segmenter
from quadrupedgpt.reasoning.base import Reasoner
from quadrupedgpt.skills.sim_runner import SimSkillRunner
from quadrupedgpt.world.build import World

GAITS = ("presets", "lss")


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


def attach_navigation(runner: SimSkillRunner, world: World, reasoner: Reasoner,
                      options: NavigationOptions = NavigationOptions(), trace: Any = None) -> RunMap:
    """Register navigate_to on ``runner`` (the runner's sim must hold ``world``); every reasoner
    question it asks (costs, LSS ranges) goes to ``reasoner``, every walk's events to ``trace`` (an
    :class:`~quadrupedgpt.agent.trace.Trace`). Set-up errors (missing segmenter weights, a bad executor)
    are raised here, before anything moves."""
    segmenter = make_segmenter(options.segmenter)
    check = getattr(segmenter, "check", None)
    if check is not None:
        check()
    if options.gaits == "presets":
        gaits: Any = PresetGaits()
    else:
        gaits = LSSGaits(cache_dir=options.lss_cache_dir, workers=options.lss_workers, reasoner=reasoner,
                         executor=options.lss_executor, ray_address=options.ray_address)
    config = options.nav_config if options.nav_config is not None else NavConfig()
    on_event = trace.event if trace is not None else None
    return register_navigate_to(runner, world, reasoner, segmenter, gaits, config, on_event=on_event)


def save_final_maps(run_map: RunMap | None, out_dir: Path, world_name: str = "") -> list[Path]:
    """The run's one semantic map and the last walk's cost map, with every walk's path (where the robot
    walked), as PNGs (none if nothing was navigated)."""
    if run_map is None or run_map.last is None or run_map.mapper is None:
        return []
    from quadrupedgpt.mapping.pictures import save_map_figure
    from quadrupedgpt.outputs import atomic_path

    result = run_map.last
    step = result.outcome.last_step
    cost = step.cost_map.cost if step is not None and step.cost_map is not None else None
    geometry = run_map.mapper.map.geometry
    tracks = run_map.tracks()
    path_rc = geometry.world_to_rc(np.concatenate(tracks)[:, 1:3]) if tracks else None
    walks = "; ".join(f"'{r.task.goal.describe()}' {r.outcome.ending.value}" for r in run_map.results)
    title = f"{world_name}: {len(run_map.results)} walk(s): {walks}"
    out = Path(out_dir)
    for name, layer in (("semantic_map.png", None), ("cost_map.png", cost)):
        with atomic_path(out / name) as tmp:
            save_map_figure(tmp, run_map.mapper.map, layer, path_rc, title=title[:160])
    return [out / "semantic_map.png", out / "cost_map.png"]
