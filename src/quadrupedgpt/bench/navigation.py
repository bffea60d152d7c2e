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
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from quadrupedgpt.bench.navigation_episode import run_seed
from quadrupedgpt.bench.navigation_report import aggregate, output_stem, pictures, write_markdown
from quadrupedgpt.errors import ConfigError
from quadrupedgpt.navigation.config import NavConfig
from quadrupedgpt.navigation.task import STRATEGIES


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--strategy", choices=(*STRATEGIES, "both"), default="both")
    p.add_argument("--worlds", type=int, default=30, help="number of seeded episodes per strategy")
    p.add_argument("--seed0", type=int, default=0)
    p.add_argument("--workers", type=int, default=1, help="episodes in parallel (processes)")
    p.add_argument("--timeout-s", type=float, default=60.0)
    p.add_argument("--blind", action="store_true", help="the controller walks blind (no height map)")
    p.add_argument("--gaits", choices=("presets", "lss"), default="presets",
                   help="behaviour per terrain: the expert presets, or LSS decisions (a search per terrain "
                        "and worker process unless --lss-cache-dir holds them)")
    p.add_argument("--lss-cache-dir", default=None, help="LSS decision cache folder (with --gaits lss)")
    p.add_argument("--no-media", action="store_true", help="skip the video and the map pictures")
    p.add_argument("--json", type=Path, default=None, help="write every episode here (default: next to the .md)")
    p.add_argument("--out-dir", type=Path, default=Path("benchmarks"))
    p.add_argument("--report-only", action="store_true",
                   help="rewrite the Markdown from the JSON of an earlier run (no simulation)")


def run(args: argparse.Namespace) -> int:
    os.environ.setdefault("MUJOCO_GL", "egl")
    if args.report_only:
        return _report_only(args)
    if args.worlds < 1 or args.workers < 1:
        raise ConfigError(f"--worlds and --workers must be >= 1, got {args.worlds} and {args.workers}")
    strategies = STRATEGIES if args.strategy == "both" else (args.strategy,)
    config = NavConfig(timeout_s=args.timeout_s, perceptive=not args.blind)
    jobs = [(seed, s) for s in strategies for seed in range(args.seed0, args.seed0 + args.worlds)]
    results = []

    def done(r: dict) -> None:
        results.append(r)
        print(f"[{len(results)}/{len(jobs)}] {r['strategy']} seed {r['seed']}: {r['ending']} "
              f"(success {r['success']}, {r['instruction']!r}, {r['sim_time_s']:.1f} s sim, "
              f"{r['hazard_time_s']:.1f} s on hazards, falls {r['falls']})", flush=True)

    if args.workers > 1:
        with ProcessPoolExecutor(args.workers) as ex:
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
    path_json.write_text(json.dumps({"config": {"timeout_s": args.timeout_s, "perceptive": not args.blind,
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
    run_args = {**vars(args), **{k: v for k, v in config.items() if k != "perceptive"},
                "blind": not config.get("perceptive", True), "worlds": len(data["episodes"]) // len(summary)}
    media = {} if stem != "navigation" else {
        p.stem.removeprefix("navigation_"): p.name for p in sorted(args.out_dir.glob("navigation_*"))
        if p.suffix in (".png", ".mp4")}
    md = write_markdown(args.out_dir / f"{stem}.md", summary, data["episodes"], media, run_args)
    print(md.read_text())
    return 0
