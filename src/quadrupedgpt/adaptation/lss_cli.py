"""``quadrupedgpt lss``: one LSS decision for a benchmark terrain, or for a described real scene.

Prints the located levels and ranges, the number of candidates, the simulation cost and the winner
with its metrics (on the selection seeds). ``--json`` writes the whole decision.
"""

from __future__ import annotations

import argparse
import json
import sys

from tqdm import tqdm

from quadrupedgpt.adaptation.bridge import lss_for_scene
from quadrupedgpt.adaptation.cache import DecisionCache
from quadrupedgpt.adaptation.config import LSSConfig, halving_for
from quadrupedgpt.adaptation.executors import EXECUTORS, ExecutorConfig, make_executor
from quadrupedgpt.adaptation.lss import LSSDecision, describe, grid_size, planned_jobs, run_lss
from quadrupedgpt.locomotion.conditions import add_condition_arguments, episode_config, terrain_from_args
from quadrupedgpt.outputs import check_count, check_number, check_output_file, check_text, write_text_atomic
from quadrupedgpt.reasoning.cli_args import add_reasoner_arguments, reasoner_from_args
from quadrupedgpt.terrain import TERRAIN_NAMES, get_terrain


def add_lss_arguments(p: argparse.ArgumentParser) -> None:
    """Flags shared by ``lss`` and ``bench adaptation``."""
    g = p.add_argument_group("LSS")
    g.add_argument("--executor", "--lss-executor", dest="executor", choices=sorted(EXECUTORS), default="local",
                   help="where candidates are simulated: local processes, or ray (a cluster at --ray-address or "
                        "$RAY_ADDRESS, else a local Ray instance)")
    g.add_argument("--workers", type=int, default=0, help="parallel simulations (0: all CPUs)")
    g.add_argument("--ray-address", default=None, help="join this Ray cluster (default: $RAY_ADDRESS, else a local "
                   "instance)")
    g.add_argument("--selection-seeds", type=int, default=1, help="terrain seeds per candidate (robust selection)")
    g.add_argument("--control-steps", type=int, default=250, help="episode length at 50 Hz")
    g.add_argument("--full-grid", action="store_true", help="simulate every candidate fully (no halving)")
    g.add_argument("--halving-keep", type=float, default=0.1, help="fraction kept at each halving rung")
    g.add_argument("--edge-rounds", type=int, default=1,
                   help="rounds of edge search one sampling interval past a range edge the winner sits on "
                        "(0: inside the located ranges only, as the paper)")
    g.add_argument("--fallback", choices=["full", "medium"], default="full",
                   help="range searched for a parameter whose location fell back")
    g.add_argument("--cache-dir", default=None, help="reuse decisions stored here (per terrain + reasoner + config)")
    add_condition_arguments(p)


def lss_config_from_args(args: argparse.Namespace) -> LSSConfig:
    check_count(args.selection_seeds, "--selection-seeds", 1, 1000)
    check_count(args.edge_rounds, "--edge-rounds", 0, 20)
    check_count(args.control_steps, "--control-steps", 1, 100_000)
    check_count(args.workers, "--workers", 0, 4096)
    check_number(args.halving_keep, "--halving-keep", 0.0, 1.0, low_open=True)
    halving = None if args.full_grid else halving_for(args.control_steps, args.halving_keep)
    return LSSConfig(control_steps=args.control_steps, selection_seeds=tuple(range(args.selection_seeds)),
                     fallback=args.fallback, halving=halving, edge_rounds=args.edge_rounds,
                     episode=episode_config(args))


def executor_from_args(args: argparse.Namespace):
    return make_executor(ExecutorConfig(args.executor, args.workers, args.ray_address))


def grow_bar(bar: tqdm):
    """A ``planned`` callback for :func:`run_lss` that adds the episodes to ``bar``'s total."""
    def more(n: int) -> None:
        bar.total += n
        bar.refresh()
    return more


def add_arguments(p: argparse.ArgumentParser) -> None:
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--terrain", choices=TERRAIN_NAMES, help="a benchmark terrain")
    where.add_argument("--scene", help="a real scene in words: matched to a benchmark terrain first")
    where.add_argument("--terrain-json", metavar="JSON", help='any terrain, e.g. \'{"kind": "stairs", '
                       '"step_width_m": 0.3, "step_height_m": -0.15}\' (negative: upward from the start)')
    p.add_argument("--image", default=None, help="a camera image of the scene (LMM backends only)")
    p.add_argument("--json", default=None, help="write the decision to this JSON file")
    add_reasoner_arguments(p)
    add_lss_arguments(p)


def report(d: LSSDecision) -> str:
    lines = [f"terrain: {d.terrain}  (reasoner read: {d.description!r})", "located:"]
    for name, level in d.levels.items():
        lo, hi = d.ranges[name]
        note = f"  FELL BACK ({d.fallback[name]})" if name in d.fallback else ""
        lines.append(f"  {name:16s} {level:10s} {lo:g}..{hi:g}{note}")
    lines.append(f"  gait             {d.gait}")
    steps_s = d.simulated_steps / d.wall_s if d.wall_s > 0 else float("nan")
    lines.append(f"candidates: {d.n_candidates}; simulated {d.simulated_steps} control steps "
                 f"({d.simulated_steps / max(1, d.full_grid_steps):.0%} of the full grid's {d.full_grid_steps})")
    lines += [f"  rung {r['steps']:4d} steps: {r['candidates']} candidates" for r in d.rungs]
    if d.grid_winner and d.grid_winner != d.winner:
        lines.append(f"grid winner: {json.dumps(d.grid_winner)}  r_vxy {d.grid_metrics['r_vxy']:.2f}")
    for r in d.edge_search:
        moves = ", ".join(f"{k} {'/'.join(f'{x:+g}' for x in v)}" for k, v in r["moves"].items())
        lines.append(f"edge search ({moves}): {r['candidates']} neighbours, {r['simulated_steps']} steps, best "
                     f"r_vxy {r['best_metrics']['r_vxy']:.2f}: " + ("adopted" if r["adopted"] else "winner kept"))
    lines.append(f"wall time: {d.wall_s:.1f} s ({steps_s:.0f} control steps/s)" + ("  [cached]" if d.cached else ""))
    lines.append(f"winner: {json.dumps(d.winner)}")
    lines.append("metrics (selection seeds): " + ", ".join(f"{k} {v:.2f}" for k, v in d.metrics.items())
                 + f", falls {d.falls}")
    return "\n".join(lines)


def check_inputs(args: argparse.Namespace) -> None:
    """What can fail before the search: the scene text, the image, the --json path (one line each)."""
    if args.scene is not None:
        check_text(args.scene, "--scene")
    if args.image is not None:
        from quadrupedgpt.reasoning.images import check_image_file

        check_image_file(args.image, "--image")
    if args.json:
        check_output_file(args.json, "--json", ".json")


def run(args: argparse.Namespace) -> int:
    check_inputs(args)
    config = lss_config_from_args(args)
    reasoner = reasoner_from_args(args)
    executor = executor_from_args(args)
    cache = DecisionCache(args.cache_dir) if args.cache_dir else None
    terrain = terrain_from_args(args) if args.terrain_json else args.terrain
    if args.terrain:
        get_terrain(args.terrain)
    description = args.scene or describe(terrain)
    loc = reasoner.locate_ranges(description, args.image)
    total = planned_jobs(grid_size(loc, config), config)
    try:
        with tqdm(total=total, desc="LSS episodes", file=sys.stderr) as bar:
            more = grow_bar(bar)
            if args.scene:
                match, d = lss_for_scene(args.scene, reasoner, executor, config, args.image, cache, bar.update,
                                         location=loc, planned=more)
                print(f"scene matched to benchmark terrain {match.terrain}: {match.reason}")
            else:
                d = run_lss(terrain, reasoner, executor, config, cache=cache, progress=bar.update,
                            location=loc, planned=more)
    finally:
        executor.close()
    print(report(d))
    if args.json:
        write_text_atomic(args.json, json.dumps(d.to_dict(), indent=2))
    return 0
