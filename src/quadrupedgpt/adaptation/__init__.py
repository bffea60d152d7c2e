"""Location-Simulation-Selection (LSS) and its baselines.

>>> from quadrupedgpt.adaptation import LSSConfig, make_executor, run_lss
>>> from quadrupedgpt.reasoning import make_reasoner
>>> d = run_lss("upward_stairs", make_reasoner(), make_executor())     # doctest: +SKIP
>>> d.params, d.metrics, d.simulated_steps, d.wall_s                  # doctest: +SKIP

Pieces: :mod:`.sampling` (the grid), :mod:`.executors` (local pool, Ray), :mod:`.simulate` (episodes),
:mod:`.selection` (r_vxy and tie-breaks), :mod:`.halving` (successive halving), :mod:`.cache`
(decisions on disk), :mod:`.lss` (the pipeline), :mod:`.methods` (baselines and ablation),
:mod:`.bridge` (a real scene -> benchmark terrain -> LSS).
"""

from quadrupedgpt.adaptation.bridge import lss_for_scene
from quadrupedgpt.adaptation.cache import DecisionCache
from quadrupedgpt.adaptation.config import LSSConfig, halving_for
from quadrupedgpt.adaptation.errors import AdaptationError, ExecutorError
from quadrupedgpt.adaptation.executors import EXECUTORS, Executor, ExecutorConfig, make_executor
from quadrupedgpt.adaptation.halving import HalvingConfig, successive_halving
from quadrupedgpt.adaptation.lss import LSSDecision, run_lss, simulate_and_select
from quadrupedgpt.adaptation.sampling import candidate_grid, count_candidates
from quadrupedgpt.adaptation.selection import Score, select_best

__all__ = [
    "EXECUTORS", "AdaptationError", "DecisionCache", "Executor", "ExecutorConfig", "ExecutorError",
    "HalvingConfig", "LSSConfig", "LSSDecision", "Score", "candidate_grid", "count_candidates",
    "halving_for", "lss_for_scene", "make_executor", "run_lss", "select_best", "simulate_and_select",
    "successive_halving",
]
