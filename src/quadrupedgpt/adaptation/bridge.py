"""Sim-to-real bridge: a real scene (text and/or a camera image) -> the closest benchmark terrain -> LSS.

``reasoner.match_sim_terrain`` names the benchmark terrain; the reasoner then locates ranges from the
scene description itself (it is the real ground the robot will walk on) and the candidates are
simulated on the matched terrain.
"""

from __future__ import annotations

from collections.abc import Callable

from quadrupedgpt.adaptation.cache import DecisionCache
from quadrupedgpt.adaptation.config import LSSConfig
from quadrupedgpt.adaptation.executors import Executor, Progress
from quadrupedgpt.adaptation.lss import LSSDecision, run_lss
from quadrupedgpt.adaptation.simulate import SimJob, SimOutcome, simulate
from quadrupedgpt.reasoning import ImageInput, RangeLocation, Reasoner, TerrainMatch


def lss_for_scene(description: str, reasoner: Reasoner, executor: Executor, config: LSSConfig | None = None,
                  image: ImageInput | None = None, cache: DecisionCache | None = None,
                  progress: Progress | None = None,
                  sim: Callable[[SimJob], SimOutcome] = simulate,
                  location: RangeLocation | None = None,
                  planned: Callable[[int], None] | None = None) -> tuple[TerrainMatch, LSSDecision]:
    """The matched terrain and the LSS decision made on it."""
    config = config or LSSConfig()
    match = reasoner.match_sim_terrain(description, image)
    decision = run_lss(match.terrain, reasoner, executor, config, description=description, image=image,
                       cache=cache, progress=progress, sim=sim, location=location, planned=planned)
    return match, decision
