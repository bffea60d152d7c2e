"""``quadrupedgpt bench navigation``: navigate_to closed loop over seeded worlds, cost map vs no cost.

Each episode (``navigation/scenarios.py``): a seeded room, an instruction (find X; reach X through Y;
reach X avoiding Z; safely find X; go to the coloured X), the Go2 walking with the MPC controller,
the head camera at 5 Hz, the oracle segmenter and the offline reasoner. Writes
``benchmarks/navigation.md`` (+ ``.json`` with every episode), a chase video of one episode and map/path
PNGs (``navigation_*.png``).
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import as_completed
from pathlib import Path

from quadrupedgpt.bench.navigation_episode import run_seed
from quadrupedgpt.bench.navigation_report import aggregate, output_stem, pictures, write_markdown
from quadrupedgpt.errors import ConfigError
from quadrupedgpt.estimation.senses import Ground, SensingConfig, StateSource
from quadrupedgpt.navigation.config import NavConfig
from quadrupedgpt.navigation.task import STRATEGIES
from quadrupedgpt.outputs import check_number, check_output_dir, check_output_file, check_seed
from quadrupedgpt.robot.processes import simulation_pool


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--strategy", choices=(*STRATEGIES, "both"), default="both")
    p.add_argument("--worlds", type=int, default=30, help="number of seeded episodes per strategy")
    p.add_argument("--seed0", type=int, default=0)
    p.add_argument("--workers", type=int, default=1, help="episodes in parallel (processes)")
    p.add_argument("--timeout-s", type=float, default=60.0)
    p.add_argument("--ground", choices=[m.value for m in Ground], default=Ground.PERCEIVED.value,
                   help="the controller's ground: the elevation map from the depth camera (default), the "
                        "world's own heights (ablation) or none")
    p.add_argument("--blind", action="store_true", help="the same as --ground blind")
    p.add_argument("--state", choices=[m.value for m in StateSource], default=StateSource.ESTIMATED.value,
                   help="the base state: estimated from the robot's sensors (default) or the simulator's")
    p.add_argument("--gaits", choices=("presets", "lss"), default="presets",
                   help="behaviour per terrain: the expert presets, or LSS decisions (a search per terrain "
                        "and worker process unless --lss-cache-dir holds them)")
    p.add_argument("--lss-cache-dir", default=None, help="LSS decision cache folder (with --gaits lss)")
    p.add_argument("--no-media", action="store_true", help="skip the video and the map pictures")
    p.add_argument("--json", type=Path, default=None, help="write every episode here (default: next to the .md)")
    p.add_argument("--out-dir", type=Path, default=Path("out/bench"), help="report folder (benchmarks: the checked-in tables)")
    p.add_argument("--report-only", action="store_true",
                   help="rewrite the Markdown from the JSON of an earlier run (no simulation)")


def run(args: argparse.Namespace) -> int:
    if args.report_only:
        return _report_only(args)
    if args.worlds < 1 or args.workers < 1:
        raise ConfigError(f"--worlds and --workers must be >= 1, got {args.worlds} and {args.workers}")
    check_seed(args.seed0, "--seed0")
    check_number(args.timeout_s, "--timeout-s", 0.0, 3600.0, low_open=True)
    check_output_dir(args.out_dir)
    if args.json:
        check_output_file(args.json, "--json", ".json")
    strategies = STRATEGIES if args.strategy == "both" else (args.strategy,)
    if args.blind:
        args.ground = Ground.BLIND.value
    config = NavConfig(timeout_s=args.timeout_s, sensing=SensingConfig(ground=args.ground, state=args.state))
    jobs = [(seed, s) for s in strategies for seed in range(args.seed0, args.seed0 + args.worlds)]
    results = []

    def done(r: dict) -> None:
        results.append(r)
        print(f"[{len(results)}/{len(jobs)}] {r['strategy']} seed {r['seed']}: {r['ending']} "
              f"(success {r['success']}, {r['instruction']!r}, {r['sim_time_s']:.1f} s sim, "
              f"{r['hazard_time_s']:.1f} s on hazards, falls {r['falls']})", flush=True)

    if args.workers > 1:
        with simulation_pool(args.workers) as ex:
            futures = [ex.submit(run_seed, seed, s, config, args.gaits, args.lss_cache_dir) for seed, s in jobs]
            for f in as_completed(futures):
                done(f.result())
        order = {j: i for i, j in enumerate(jobs)}
        results.sort(key=lambda r: order[(r["seed"], r["strategy"])])
    else:
        for seed, s in jobs:
            done(run_seed(seed, s, config, args.gaits, args.lss_cache_dir))
    summary = aggregate(results)
    args.out_dir.mkdir(parents=True, exist_ok=True)
    stem = output_stem(vars(args))
    path_json = args.json or args.out_dir / f"{stem}.json"
    path_json.write_text(json.dumps({"config": {"timeout_s": args.timeout_s, **config.sensing.describe(),
                                                "workers": args.workers, "strategy": args.strategy,
                                                "seed0": args.seed0, "gaits": args.gaits},
                                     "summary": summary, "episodes": results}, indent=1))
    # the pictures belong to the default run (both strategies, height map): a variant keeps them
    media = {} if args.no_media or stem != "navigation" else pictures(args.out_dir, config)
    md = write_markdown(args.out_dir / f"{stem}.md", summary, results, media, vars(args))
    print(md.read_text())
    ok = summary.get("costmap", {}).get("success_rate", 0.0) >= 0.9 if "costmap" in summary else True
    return 0 if ok else 1


def _report_only(args: argparse.Namespace) -> int:
    stem = output_stem(vars(args))
    path_json = args.json or args.out_dir / f"{stem}.json"
    data = json.loads(path_json.read_text())
    summary = aggregate(data["episodes"])
    config = data.get("config", {})
    legacy = {"ground": "truth" if config["perceptive"] else "blind", "state": "truth"} \
        if "perceptive" in config else {}            # a run made before the robot sensed for itself
    run_args = {**vars(args), **{k: v for k, v in config.items() if k != "perceptive"}, **legacy,
                "worlds": len(data["episodes"]) // len(summary)}
    media = {} if stem != "navigation" else {
        p.stem.removeprefix("navigation_"): p.name for p in sorted(args.out_dir.glob("navigation_*"))
        if p.suffix in (".png", ".mp4")}
    md = write_markdown(args.out_dir / f"{stem}.md", summary, data["episodes"], media, run_args)
    print(md.read_text())
    return 0
