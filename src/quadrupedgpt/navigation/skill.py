"""navigate_to as a skill of the :class:`SimSkillRunner`.

>>> runner = SimSkillRunner(world_sim(world))                     # doctest: +SKIP
>>> register_navigate_to(runner, world)                          # doctest: +SKIP
>>> runner.run("navigate_to", {"instruction": "find the red ball"})   # doctest: +SKIP
SkillResult(ok=True, reason='', ..., data={'ending': 'reached', ...})

The runner's sim must have been built with ``world`` in its scene (:func:`.session.world_sim`).
``ok`` is the navigator's success (within 0.5 m of the goal instance on its map); otherwise ``reason``
holds the ending and why (timeout, fell, no_reachable_goal). ``data`` holds the scores, including the
ground-truth distance to the goal. Gaits default to :class:`~.gaits.LSSGaits` (one LSS search per
terrain kind met, minutes each unless cached; pass ``cache_dir``) — pass ``gaits=PresetGaits()`` for
the expert presets.
"""

from __future__ import annotations

from typing import Any

from quadrupedgpt.navigation.config import NavConfig
from quadrupedgpt.navigation.gaits import GaitSource, LSSGaits
from quadrupedgpt.navigation.heightmap import HeightMap
from quadrupedgpt.navigation.session import navigate
from quadrupedgpt.reasoning import Reasoner, make_reasoner
from quadrupedgpt.skills.registry import SkillCall
from quadrupedgpt.skills.runner import Outcome
from quadrupedgpt.skills.sim_runner import SimSkillRunner
from quadrupedgpt.world.build import World


def register_navigate_to(runner: SimSkillRunner, world: World, reasoner: Reasoner | None = None,
                         segmenter: Any = None, gaits: GaitSource | None = None,
                         config: NavConfig = NavConfig(), strategy: str = "costmap",
                         cache_dir: str | None = None) -> None:
    """Register ``navigate_to(instruction)`` on ``runner`` for ``world`` (see the module docstring)."""
    reasoner = reasoner if reasoner is not None else make_reasoner()
    gait_source = gaits if gaits is not None else LSSGaits(cache_dir=cache_dir, reasoner=reasoner)
    heights = HeightMap.from_world(world)

    def navigate_to(run: SimSkillRunner, call: SkillCall) -> Outcome:
        result = navigate(run, world, str(call.args["instruction"]), reasoner, segmenter, gait_source, config,
                          strategy, heights)
        o = result.outcome
        data = {**result.summary(), "trajectory": result.monitor.track.trajectory[::10]}
        return Outcome(o.ok, "" if o.ok else f"{o.ending.value}: {o.reason}", data)

    runner.register("navigate_to", navigate_to)
