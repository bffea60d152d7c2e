"""navigate_to as a skill of the :class:`SimSkillRunner`: the one implementation, registered by the agent
and by anyone else who walks the simulated Go2 to a target.

>>> runner = SimSkillRunner(world_sim(world))                     # doctest: +SKIP
>>> run_map = register_navigate_to(runner, world, reasoner, gaits=PresetGaits())   # doctest: +SKIP
>>> runner.run("navigate_to", {"instruction": "find the red ball",
...                            "goal": {"category": "ball", "color": "red"}})   # doctest: +SKIP
SkillResult(ok=True, reason='', ..., data={'ending': 'reached', ...})

The call's arguments are the plan's validated ones (``skills.registry``; the planner gives every
navigate_to a goal; a call made by hand with only ``instruction`` has its target read once by the
reasoner, as the planner does): goal (category, colour, ordinal, relation), through, avoid and cautious become the
:class:`~.task.NavTask` as they are, without reading the words again; the words only go to the
reasoner's cost table. Every walk of the runner shares one :class:`~.session.RunMap` (returned), so a
walk re-planned after a failure keeps what the walks before it mapped. ``ok`` is the navigator's success
(within the success radius of the goal instance on its map); otherwise ``reason`` holds the ending
(:class:`~.endings.Ending`) and why, and ``data`` the scores, including the ground-truth distance to the
goal. ``on_event(kind, **fields)`` hears the walk's status changes, gait switches and inner stand_ups.
Gaits default to :class:`~.gaits.LSSGaits` (one LSS search per terrain kind met, minutes each unless
cached; pass ``cache_dir``) — pass ``gaits=PresetGaits()`` for the expert presets.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from quadrupedgpt.navigation.config import NavConfig
from quadrupedgpt.navigation.errors import NavigationError
from quadrupedgpt.navigation.gaits import GaitSource, LSSGaits
from quadrupedgpt.navigation.heightmap import HeightMap
from quadrupedgpt.navigation.session import RunMap, navigate
from quadrupedgpt.navigation.task import NavRequest
from quadrupedgpt.reasoning import Reasoner, make_reasoner
from quadrupedgpt.skills.registry import SkillCall
from quadrupedgpt.skills.runner import Outcome
from quadrupedgpt.skills.sim_runner import SimSkillRunner
from quadrupedgpt.world.build import World


def register_navigate_to(runner: SimSkillRunner, world: World, reasoner: Reasoner | None = None,
                         segmenter: Any = None, gaits: GaitSource | None = None,
                         config: NavConfig = NavConfig(), strategy: str = "costmap",
                         cache_dir: str | None = None, run_map: RunMap | None = None,
                         on_event: Callable[..., None] | None = None) -> RunMap:
    """Register ``navigate_to`` on ``runner`` for ``world`` (see the module docstring); the run's map."""
    reasoner = reasoner if reasoner is not None else make_reasoner()
    gait_source = gaits if gaits is not None else LSSGaits(cache_dir=cache_dir, reasoner=reasoner)
    heights = HeightMap.from_world(world)
    run_map = run_map if run_map is not None else RunMap()

    def navigate_to(run: SimSkillRunner, call: SkillCall) -> Outcome:
        try:   # a call made by hand with only words gets its target read once, as the planner would
            request = (NavRequest.from_args(call.args) if call.args.get("goal")
                       else NavRequest.from_instruction(reasoner, str(call.args["instruction"])))
        except NavigationError as exc:
            return Outcome(False, str(exc), {"error": "no_goal"})
        result = navigate(run, world, request, reasoner, segmenter, gait_source, config, strategy, heights,
                          run_map=run_map, on_event=on_event)
        o = result.outcome
        data = {**result.summary(), "trajectory": result.monitor.track.trajectory[::10]}
        return Outcome(o.ok, "" if o.ok else f"{o.ending.value}: {o.reason}", data)

    runner.register("navigate_to", navigate_to)
    return run_map
