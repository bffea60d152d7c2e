"""``quadrupedgpt run``: the main job.

Until the full agent exists, the main job shows the walking Go2: with the expert presets it walks
across each benchmark terrain (flat, slopes, stairs, uneven ground) in turn, prints the four metrics
per terrain, and writes one MP4 of all of it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from quadrupedgpt.locomotion.episode import EpisodeConfig
from quadrupedgpt.locomotion.presets import expert_params
from quadrupedgpt.locomotion.video import FPS, record_episode
from quadrupedgpt.render import VideoWriter
from quadrupedgpt.terrain import TERRAIN_NAMES, get_terrain


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--video", default="out/demo.mp4", help="MP4 to write (default out/demo.mp4)")
    p.add_argument("--seconds", type=float, default=5.0, help="seconds per terrain")
    p.add_argument("--seed", type=int, default=0)


def run(args: argparse.Namespace) -> int:
    cfg = EpisodeConfig(control_steps=int(round(args.seconds * 50)))
    Path(args.video).parent.mkdir(parents=True, exist_ok=True)
    falls = 0
    with VideoWriter(args.video, fps=FPS) as writer:
        for name in TERRAIN_NAMES:
            terrain = get_terrain(name, seed=args.seed)
            r = record_episode(terrain, expert_params(name), args.seed, cfg, args.video, writer=writer)
            falls += r.fell
            status = f"FELL ({r.fall_reason})" if r.fell else "no fall"
            print(f"{name:16s} r_vxy {r.metrics['r_vxy']:5.1f}%  r_wz {r.metrics['r_wz']:5.1f}%  "
                  f"r_cf {r.metrics['r_cf']:5.1f}%  r_cv {r.metrics['r_cv']:5.1f}%  "
                  f"{r.distance_m:4.1f} m  {status}", flush=True)
    print(f"video: {args.video}")
    return 0
