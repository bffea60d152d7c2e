"""``quadrupedgpt walk``: the simulated Go2 walks on a terrain; prints the metrics, optionally a video."""

from __future__ import annotations

import argparse
import json

from quadrupedgpt.locomotion.conditions import (
    add_condition_arguments,
    add_terrain_arguments,
    episode_config,
    terrain_from_args,
)
from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.locomotion.episode import run_episode
from quadrupedgpt.locomotion.presets import resolve_params
from quadrupedgpt.outputs import check_number, check_output_file, check_seed
from quadrupedgpt.terrain.draws import benchmark_like


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_terrain_arguments(p)
    add_condition_arguments(p)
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
    check_number(args.seconds, "--seconds", 0.02, 600)          # at least one 50 Hz control step
    check_seed(args.seed)
    for flag, value, limit in (("--vx", args.vx, 3.0), ("--vy", args.vy, 2.0), ("--wz", args.wz, 4.0)):
        check_number(value, flag, -limit, limit)
    if args.video:
        check_output_file(args.video, "--video", ".mp4")
    terrain = terrain_from_args(args, seed=args.seed)
    params = resolve_params(args.params if args.params is not None else args.preset, benchmark_like(terrain))
    cfg = episode_config(args, control_steps=int(round(args.seconds * 50)),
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
        c = summary["conditions"]
        print(f"  ground {c['ground']}, state {c['state']}, model {c['model']}"
              + (f", dynamics {json.dumps(summary['dynamics'])}" if c["randomize"] else ""))
        print("  " + "  ".join(f"{k} {summary[k]:.1f}%" for k in ("r_vxy", "r_wz", "r_cf", "r_cv")))
        print(f"  distance {summary['distance_m']:.2f} m in {result.sim_time_s:.1f} s; "
              + (f"UNSTABLE: {result.unstable}" if result.unstable
                 else f"FELL: {result.fall_reason}" if result.fell else "no fall"))
        if args.video:
            print(f"  video: {args.video}")
    return 1 if result.fell or result.unstable else 0
