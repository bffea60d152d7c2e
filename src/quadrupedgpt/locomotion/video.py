"""Episodes recorded to MP4 with the offscreen renderer (25 frames per second of simulated time)."""

from __future__ import annotations

from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.locomotion.episode import EpisodeConfig, EpisodeResult, run_episode
from quadrupedgpt.render import Renderer, TrackingCamera, VideoWriter
from quadrupedgpt.terrain import Terrain

FPS = 25


def record_episode(terrain: Terrain, params: BehaviorParams, seed: int, config: EpisodeConfig,
                   path: str, writer: VideoWriter | None = None, width: int = 640,
                   height: int = 360) -> EpisodeResult:
    """Run an episode and write its frames to ``path`` (or append to an open ``writer``)."""
    every = max(1, int(round(config.control_hz / FPS)))
    state: dict = {"renderer": None, "k": 0}

    def grab(sim) -> None:
        if state["renderer"] is None:
            state["renderer"] = Renderer(sim.model, sim.data, width, height,
                                         TrackingCamera(distance_m=2.2, azimuth_deg=-60, elevation_deg=-18))
        if state["k"] % every == 0:
            out.append(state["renderer"].frame())
        state["k"] += 1

    if writer is not None:
        out = writer
        try:
            return run_episode(terrain, params, seed, config, on_control_step=grab)
        finally:
            if state["renderer"] is not None:
                state["renderer"].close()
    with VideoWriter(path, fps=FPS) as out:
        try:
            return run_episode(terrain, params, seed, config, on_control_step=grab)
        finally:
            if state["renderer"] is not None:
                state["renderer"].close()
