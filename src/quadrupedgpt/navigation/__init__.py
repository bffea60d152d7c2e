"""navigate_to in simulation: the closed loop of camera, mapping, planning, gait switching and the MPC
controller on the simulated Go2 (see ``docs/navigation.md``).

>>> from quadrupedgpt.navigation import register_navigate_to, world_sim   # doctest: +SKIP
"""

from quadrupedgpt.navigation.config import NavConfig
from quadrupedgpt.navigation.endings import FINAL_ENDINGS, Ending
from quadrupedgpt.navigation.errors import NavigationError
from quadrupedgpt.navigation.gaits import GaitBlender, LSSGaits, PresetGaits, benchmark_terrain
from quadrupedgpt.navigation.heightmap import HeightMap
from quadrupedgpt.navigation.loop import NavigationLoop, NavOutcome
from quadrupedgpt.navigation.session import NavResult, RunMap, navigate, world_sim
from quadrupedgpt.navigation.skill import register_navigate_to
from quadrupedgpt.navigation.task import STRATEGIES, NavRequest, NavTask, resolve_task

__all__ = ["FINAL_ENDINGS", "STRATEGIES", "Ending", "GaitBlender", "HeightMap", "LSSGaits", "NavConfig", "NavOutcome",
           "NavRequest", "NavResult", "NavTask", "NavigationError", "NavigationLoop", "PresetGaits", "RunMap",
           "benchmark_terrain", "navigate", "register_navigate_to", "resolve_task", "world_sim"]
