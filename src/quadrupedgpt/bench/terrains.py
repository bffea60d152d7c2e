"""``quadrupedgpt bench terrains``: the Go2 on terrains drawn over the whole range it must walk.

``--count`` terrains from :data:`quadrupedgpt.terrain.draws.FAMILIES` in turn (stairs up and down with
risers 0.05-0.16 m and treads 0.25-0.5 m, slopes up and down to 0.5, uneven ground to 0.3 m, boxes to
0.15 m), terrain ``i`` drawn with seed ``first_seed + i``; each walked ``--seeds`` times (the episode
seed also moves the start pose and, with ``--randomize``, draws the dynamics) with the expert preset of
its family, on the perceived map and the estimated state unless the condition options say otherwise.
Writes ``bench_terrains[_<conditions>].md`` and ``.json`` (every episode, with its terrain) to
``--out-dir``; the check is no fall in at least 90 % of the episodes.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
from pathlib import Path

import numpy as np
from tqdm import tqdm

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.locomotion.conditions import add_condition_arguments, conditions_label, episode_config
from quadrupedgpt.locomotion.episode import EpisodeConfig, run_episode
from quadrupedgpt.locomotion.presets import expert_params
from quadrupedgpt.robot.processes import simulation_pool
from quadrupedgpt.terrain import terrain_from_dict
from quadrupedgpt.terrain.draws import FAMILIES, draw_terrains

NO_FALL_TARGET = 0.9


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--count", type=int, default=60, help="terrains drawn (the families in turn; default 60)")
    p.add_argument("--first-seed", type=int, default=0, help="terrain i is drawn with seed first_seed + i")
    p.add_argument("--seeds", type=int, default=1, help="episodes per terrain (default 1)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    add_condition_arguments(p)
    p.add_argument("--out-dir", default="benchmarks")


def _one(job: tuple[str, dict, int, EpisodeConfig]) -> dict:
    family, spec, seed, cfg = job
    terrain = terrain_from_dict(spec)
    r = run_episode(terrain, expert_params(FAMILIES[family].preset), seed, cfg)
    return {"family": family, "terrain_spec": spec, **r.summary()}


def evaluate(count: int, first_seed: int, seeds: int, workers: int, episode: EpisodeConfig) -> list[dict]:
    terrains = draw_terrains(count, first_seed)
    jobs = [(family, {**t.to_dict(), "name": t.name}, 10_000 + s, episode) for family, t in terrains
            for s in range(seeds)]
    with simulation_pool(workers) as pool:
        return list(tqdm(pool.map(_one, jobs), total=len(jobs), desc="episodes", file=sys.stderr))


def summarise(rows: list[dict]) -> dict[str, dict]:
    """Per family (and ``all``): episodes, falls, the share without a fall, mean r_vxy."""
    out: dict[str, dict] = {}
    for name in (*FAMILIES, "all"):
        sel = [r for r in rows if name in ("all", r["family"])]
        if not sel:
            continue
        falls = sum(r["fell"] for r in sel)
        out[name] = {"episodes": len(sel), "falls": falls, "no_fall": 1 - falls / len(sel),
                     "r_vxy": float(np.mean([r["r_vxy"] for r in sel]))}
    return out


def _size(spec: dict) -> str:
    kind = spec["kind"]
    if kind == "stairs":
        return f"riser {abs(spec['step_height_m']) * 100:.1f} cm, tread {spec['step_width_m'] * 100:.0f} cm"
    if kind == "slope":
        return f"slope {abs(spec['slope']):.2f}"
    return f"up to {spec['max_height_m'] * 100:.1f} cm"


def markdown(rows: list[dict], summary: dict[str, dict], command: str) -> str:
    c = rows[0]["conditions"]
    lines = ["# Locomotion on drawn terrains", "", f"Command: `{command}`", "",
             f"Ground {c['ground']}, state {c['state']}, model {c['model']}, "
             f"{'randomized' if c['randomize'] else 'nominal'} dynamics; each family's expert preset; "
             "250 control steps at v_x = 1 m/s (and on to the tile's edge).", "",
             f"Check: no fall in >= {NO_FALL_TARGET:.0%} of the episodes: "
             f"**{'yes' if summary['all']['no_fall'] >= NO_FALL_TARGET else 'no'}** "
             f"({summary['all']['no_fall']:.0%}).", "",
             "| family | episodes | falls | no fall | r_vxy |", "|---|---|---|---|---|"]
    for name, s in summary.items():
        lines.append(f"| {name} | {s['episodes']} | {s['falls']} | {s['no_fall']:.0%} | {s['r_vxy']:.1f} |")
    lines += ["", "Every episode:", "", "| terrain | size | seed | r_vxy | fell |", "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['terrain']} | {_size(r['terrain_spec'])} | {r['seed']} | {r['r_vxy']:.1f} | "
                     f"{r['fall_reason'] or ''} |")
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    if args.count < 1 or args.seeds < 1 or args.first_seed < 0 or args.workers < 1:
        raise ConfigError("--count, --seeds and --workers must be >= 1 and --first-seed >= 0; got "
                          f"{args.count}, {args.seeds}, {args.workers}, {args.first_seed}")
    episode = episode_config(args, crossing_steps=250)
    rows = evaluate(args.count, args.first_seed, args.seeds, args.workers, episode)
    summary = summarise(rows)
    command = "quadrupedgpt bench terrains " + " ".join(shlex.quote(a) for a in sys.argv[3:])
    text = markdown(rows, summary, command.strip())
    print(text)
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    stem = "bench_terrains" + (f"_{conditions_label(episode)}" if conditions_label(episode) else "")
    (out / f"{stem}.md").write_text(text)
    (out / f"{stem}.json").write_text(json.dumps({"summary": summary, "episodes": rows}, indent=1))
    return 0 if summary["all"]["no_fall"] >= NO_FALL_TARGET else 1
