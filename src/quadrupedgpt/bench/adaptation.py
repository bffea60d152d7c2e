"""``quadrupedgpt bench adaptation``: Fixed, Random, Expert, Auto, Auto+prior and Auto+LSS on the
benchmark terrains, the LSS ablation, successive halving against the full grid, and LSS speed.

Per terrain: one LSS decision with successive halving (timed), the same with the full grid, then every
method's parameter set(s) on ``--eval-seeds`` fresh seeds (1000, 1001, ...) that selection never saw
(selection uses seeds 0 .. ``--selection-seeds``-1). Writes ``benchmarks/adaptation_<backend>.md``, a
PNG bar plot of the ablation and, with ``--json``, every number.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import zlib
from dataclasses import replace
from pathlib import Path
from typing import Any

from tqdm import tqdm

from quadrupedgpt.adaptation.cache import code_fingerprint
from quadrupedgpt.adaptation.config import LSSConfig
from quadrupedgpt.adaptation.executors import ExecutorConfig
from quadrupedgpt.adaptation.lss import LSSDecision, describe, grid_size, planned_jobs, run_lss
from quadrupedgpt.adaptation.lss_cli import (
    add_lss_arguments,
    executor_from_args,
    grow_bar,
    lss_config_from_args,
)
from quadrupedgpt.adaptation.methods import ABLATION_METHODS, METHODS, MethodContext, method_params
from quadrupedgpt.adaptation.simulate import mean_metrics, score_candidates
from quadrupedgpt.bench.adaptation_report import ablation_plot, markdown
from quadrupedgpt.bench.adaptation_sweep import SCHEDULES, full_grid, rank_correlation, sweep
from quadrupedgpt.errors import QuadrupedGPTError
from quadrupedgpt.outputs import check_count, check_output_dir, check_output_file
from quadrupedgpt.reasoning.cli_args import add_reasoner_arguments, config_from_args, reasoner_from_args
from quadrupedgpt.terrain import TERRAIN_NAMES, get_terrain

EVAL_SEED0 = 1000
PAPER_TERRAINS = tuple(t for t in TERRAIN_NAMES if t != "flat")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--terrains", default=",".join(PAPER_TERRAINS), help="comma-separated terrain names")
    p.add_argument("--eval-seeds", type=int, default=5, help="fresh evaluation episodes per parameter set")
    p.add_argument("--random-sets", type=int, default=10, help="random parameter sets (Random baseline)")
    p.add_argument("--no-full-grid", action="store_true", help="skip the full-grid comparison")
    p.add_argument("--random-terrain-seeds", type=int, default=0,
                   help="selection seeds on terrains whose instance changes with the seed (uneven ground); "
                        "0: as --selection-seeds")
    p.add_argument("--json", default=None, help="also write every number to this JSON file")
    p.add_argument("--out-dir", default="out/bench", help="report folder (benchmarks: the checked-in tables)")
    p.add_argument("--label", default="", help="suffix of the output names (adaptation_<backend><label>.md)")
    add_reasoner_arguments(p)
    add_lss_arguments(p)


def raw_physics_steps_per_s(seconds: float = 2.0) -> float:
    """Control steps per wall second of bare ``mj_step`` on one core (4 physics steps per control step)."""
    from quadrupedgpt.bench.speed import measure
    return measure(seconds)["raw_rtf"] * 50.0


def seed_dependent(terrain: str) -> bool:
    """Whether the terrain's instance changes with the seed (then robust selection needs more seeds)."""
    return get_terrain(terrain, 0) != get_terrain(terrain, 1)


def bench_terrain(terrain: str, args: argparse.Namespace, reasoner, executor, config: LSSConfig,
                  bar: tqdm) -> dict[str, Any]:
    """Every number for one terrain."""
    if args.random_terrain_seeds and seed_dependent(terrain):
        config = replace(config, selection_seeds=tuple(range(args.random_terrain_seeds)))
    description = describe(terrain)
    decisions: dict[str, LSSDecision] = {}
    ctx = MethodContext(terrain, description, reasoner, lss=lambda: decisions["halving"],
                        random_sets=args.random_sets, random_seed=zlib.crc32(terrain.encode()) % 10_000)
    loc = reasoner.locate_ranges(description)
    n = grid_size(loc, config)
    bar.total += planned_jobs(n, config)
    bar.refresh()
    load = {"halving": os.getloadavg()[0]}
    decisions["halving"] = run_lss(terrain, reasoner, executor, config, description, progress=bar.update,
                                   location=loc, planned=grow_bar(bar))
    sweep_rows: list[dict[str, Any]] = []
    correlation: dict[int, float] = {}
    if not args.no_full_grid and config.halving is not None:
        bar.total += n * len(config.selection_seeds)
        load["full_grid"] = os.getloadavg()[0]
        decisions["full_grid"], per_step, steps = full_grid(terrain, reasoner, executor, config, description,
                                                            loc, bar.update)
        mine = (config.halving.rungs, config.halving.keep)
        sweep_rows = sweep(per_step, steps, SCHEDULES if mine in SCHEDULES else (*SCHEDULES, mine),
                           early_seeds=config.halving.early_seeds, early_from_step=config.halving.early_from_step)
        correlation = rank_correlation(per_step)
    # every method's parameter sets, evaluated together on the fresh seeds
    sets: dict[str, list] = {}
    errors: dict[str, str] = {}
    for name in METHODS:
        try:
            sets[name] = method_params(name, ctx)
        except QuadrupedGPTError as exc:
            errors[name] = str(exc)
    if "full_grid" in decisions:
        sets["full_grid_lss"] = [decisions["full_grid"].params]
    unique = list({p: None for ps in sets.values() for p in ps})
    seeds = tuple(range(EVAL_SEED0, EVAL_SEED0 + args.eval_seeds))
    bar.total += len(unique) * len(seeds)
    bar.refresh()
    scores = dict(zip(unique, score_candidates(executor, terrain, unique, seeds, config.control_steps,
                                               bar.update, episode=config.episode)))
    methods = {}
    for name, ps in sets.items():
        ss = [scores[p] for p in ps]
        methods[name] = {"metrics": mean_metrics(ss), "falls": sum(s.falls for s in ss),
                         "episodes": sum(s.episodes for s in ss), "params": [p.to_dict() for p in ps]}
    return {"terrain": terrain, "description": description, "methods": methods, "errors": errors,
            "decisions": {k: d.to_dict() for k, d in decisions.items()}, "eval_seeds": list(seeds),
            "sweep": sweep_rows, "rank_correlation": correlation, "load": load,
            "selection_seeds": list(config.selection_seeds)}


def terrain_list(text: str) -> list[str]:
    """The comma-separated terrain names of ``--terrains``, each checked (an unknown one is a clear error)."""
    terrains = [t.strip() for t in text.split(",") if t.strip()]
    for t in terrains:
        get_terrain(t)
    return terrains


def run(args: argparse.Namespace) -> int:
    check_count(args.eval_seeds, "--eval-seeds", 1, 10_000)
    check_count(args.random_sets, "--random-sets", 1, 10_000)
    check_count(args.random_terrain_seeds, "--random-terrain-seeds", 0, 10_000)
    check_output_dir(args.out_dir)
    if args.json:
        check_output_file(args.json, "--json", ".json")
    terrains = terrain_list(args.terrains)
    config = lss_config_from_args(args)
    reasoner = reasoner_from_args(args)
    backend = config_from_args(args).backend
    executor = executor_from_args(args)
    results = []
    try:
        raw = raw_physics_steps_per_s()
        with tqdm(total=0, desc="adaptation episodes", file=sys.stderr) as bar:
            for t in terrains:
                bar.set_postfix_str(t)
                results.append(bench_terrain(t, args, reasoner, executor, config, bar))
    finally:
        executor.close()
    workers = ExecutorConfig(args.executor, args.workers).n_workers
    meta = {"command": "quadrupedgpt bench adaptation " + " ".join(shlex.quote(a) for a in sys.argv[3:]),
            "backend": backend, "raw_steps_per_s_per_core": raw, "workers": workers,
            "config": config.to_dict(), "eval_seeds": args.eval_seeds, "random_sets": args.random_sets,
            "ablation": ABLATION_METHODS, "code_fingerprint": code_fingerprint()}
    out_dir = Path(args.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    plot = out_dir / f"adaptation_ablation_{backend}{args.label}.png"
    ablation_plot(results, plot)
    text = markdown(results, meta, plot.name)
    print(text)
    (out_dir / f"adaptation_{backend}{args.label}.md").write_text(text)
    if args.json:
        Path(args.json).write_text(json.dumps({"meta": meta, "terrains": results}, indent=1, default=str))
    return 0
