"""One navigation benchmark episode: the world, the Go2, navigate_to, the scores (SPL included)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from quadrupedgpt.navigation.config import NavConfig
from quadrupedgpt.navigation.gaits import GaitSource
from quadrupedgpt.navigation.optimal import shortest_path_m
from quadrupedgpt.navigation.session import NavResult, navigate, world_senses, world_sim
from quadrupedgpt.skills.sim_runner import SimSkillRunner
from quadrupedgpt.world.build import World


def run_world(world: World, instruction: str, strategy: str = "costmap", config: NavConfig = NavConfig(),
              gaits: GaitSource | None = None, video: Path | None = None,
              seed: int = 0) -> tuple[NavResult, dict[str, Any]]:
    """Run ``instruction`` in ``world`` from its start marker; the result and its JSON-ready scores
    (``seed``: the sensor noise)."""
    sim = world_sim(world)
    recorder = None
    if video is not None:
        from quadrupedgpt.navigation.video import ChaseRecorder

        recorder = ChaseRecorder(sim)
    runner = SimSkillRunner(sim, on_step=recorder, senses=world_senses(sim, world, config.sensing, seed))
    t0, c0 = time.perf_counter(), time.process_time()
    result = navigate(runner, world, instruction, config=config, strategy=strategy, gaits=gaits)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    if recorder is not None:
        recorder.save(video)
        recorder.close()
    x, y, _ = world.spec.markers["start"]
    optimal = shortest_path_m(world, (x, y), result.task, success_radius_m=config.success_radius_m)
    s = result.summary()
    travelled = s["path_length_m"]
    spl = float(result.success) * optimal / max(travelled, optimal) if np.isfinite(optimal) else 0.0
    s.update(world=world.name, optimal_m=round(optimal, 3), spl=round(spl, 3),
             realtime_factor=round(result.outcome.sim_time_s / wall, 2), wall_total_s=round(wall, 2),
             cpu_s=round(cpu, 2), cpu_realtime_factor=round(result.outcome.sim_time_s / cpu, 2))
    return result, s


def run_seed(seed: int, strategy: str, config: NavConfig = NavConfig(), gaits: str = "presets",
             lss_cache_dir: str | None = None) -> dict[str, Any]:
    """Benchmark episode ``seed`` under ``strategy`` (process-pool friendly). ``gaits``: "presets" or
    "lss" (LSS decisions, cached in ``lss_cache_dir`` when given)."""
    from quadrupedgpt.navigation.gaits import LSSGaits, PresetGaits
    from quadrupedgpt.navigation.scenarios import benchmark_episode

    ep = benchmark_episode(seed)
    source = LSSGaits(cache_dir=lss_cache_dir) if gaits == "lss" else PresetGaits()
    _, s = run_world(World(ep.spec), ep.instruction, strategy, config, gaits=source, seed=seed)
    return {"seed": seed, "kind": ep.kind, "hazard_patch": ep.spec.patches[0].kind, **s}
