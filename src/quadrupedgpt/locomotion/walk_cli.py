"""``quadrupedgpt walk``: the simulated Go2 walks on a terrain; prints the metrics, optionally a video."""

from __future__ import annotations

import argparse
import json

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.locomotion.episode import EpisodeConfig, run_episode
from quadrupedgpt.locomotion.presets import resolve_params
from quadrupedgpt.terrain import TERRAIN_NAMES, get_terrain


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--terrain", default="flat", help=f"one of: {', '.join(TERRAIN_NAMES)}")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--params", help='behaviour parameters as JSON, e.g. \'{"h_z": 0.25, "f": 2.5, "gait": "pace"}\'')
    g.add_argument("--preset", default=None, help="expert (per terrain, the default), fixed or default")
    p.add_argument("--seconds", type=float, default=5.0, help="duration (s)")
    p.add_argument("--vx", type=float, default=1.0, help="forward velocity command (m/s)")
    p.add_argument("--vy", type=float, default=0.0, help="lateral velocity command (m/s)")
    p.add_argument("--wz", type=float, default=0.0, help="yaw-rate command (rad/s)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--video", help="write an MP4 of the walk to this path")
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def run(args: argparse.Namespace) -> int:
    if not 0 < args.seconds <= 600:
        raise ConfigError(f"--seconds must be in (0, 600], got {args.seconds}")
    terrain = get_terrain(args.terrain, seed=args.seed)
    params = resolve_params(args.params if args.params is not None else args.preset, args.terrain)
    cfg = EpisodeConfig(control_steps=int(round(args.seconds * 50)),
                        command=VelocityCommand(args.vx, args.vy, args.wz))
    if args.video:
        from quadrupedgpt.locomotion.video import record_episode
        result = record_episode(terrain, params, args.seed, cfg, args.video)
    else:
        result = run_episode(terrain, params, args.seed, cfg)
    summary = result.summary()
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(f"terrain {summary['terrain']}  params {json.dumps(summary['params'])}")
        print("  " + "  ".join(f"{k} {summary[k]:.1f}%" for k in ("r_vxy", "r_wz", "r_cf", "r_cv")))
        print(f"  distance {summary['distance_m']:.2f} m in {result.sim_time_s:.1f} s; "
              + (f"FELL: {result.fall_reason}" if result.fell else "no fall"))
        if args.video:
            print(f"  video: {args.video}")
    return 1 if result.fell else 0
