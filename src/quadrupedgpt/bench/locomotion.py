"""``quadrupedgpt bench locomotion``: the four metrics (percent of maximum) on the benchmark terrains.

Each terrain runs ``--seeds`` episodes of 250 control steps (5 s) with v_x = 1.0 m/s; the table gives
the mean metrics over those 250 steps, the falls, and how many episodes crossed to the tile edge (4 m)
without a fall (an episode goes on for up to 250 more steps to reach the edge; metrics ignore them). Episodes run in a
process pool (``--workers``). Results go to ``benchmarks/locomotion_<params>.md`` (and ``--json``).

``--first-seed`` shifts the seeds (``--first-seed 1030 --seeds 40``: seeds 1030..1069), and
``--controller '{"local_normal_m": null}'`` overrides fields of
:class:`~quadrupedgpt.locomotion.mpc_controller.MPCControllerConfig` (``"mpc": {...}`` those of its
:class:`~quadrupedgpt.locomotion.mpc.MPCConfig`) for ablations; such a run writes
``locomotion_<params>_controller.md`` so the default table stays as it is.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import shlex
import sys
from pathlib import Path

import numpy as np
from tqdm import tqdm

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.locomotion.conditions import (
    add_condition_arguments,
    conditions_label,
    episode_config,
    terrain_from_args,
)
from quadrupedgpt.locomotion.episode import EpisodeConfig, run_episode
from quadrupedgpt.locomotion.mpc import MPCConfig
from quadrupedgpt.locomotion.mpc_controller import MPCControllerConfig
from quadrupedgpt.locomotion.presets import resolve_params
from quadrupedgpt.locomotion.rewards import METRICS
from quadrupedgpt.outputs import check_count, check_output_dir, check_output_file, check_seed
from quadrupedgpt.robot.processes import simulation_pool
from quadrupedgpt.terrain import TERRAIN_NAMES, get_terrain, terrain_from_dict
from quadrupedgpt.terrain.draws import benchmark_like


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--params", default="expert", help="expert, fixed, default, or a JSON object")
    p.add_argument("--seeds", type=int, default=10, help="episodes per terrain (default 10)")
    p.add_argument("--first-seed", type=int, default=0, help="seeds run from this one (default 0)")
    p.add_argument("--controller", metavar="JSON",
                   help="MPCControllerConfig fields to override, e.g. '{\"local_normal_m\": null}'")
    p.add_argument("--terrains", default=",".join(TERRAIN_NAMES), help="comma-separated terrain names")
    p.add_argument("--terrain-json", metavar="JSON", help="instead of --terrains: one terrain of any kind, "
                   'e.g. \'{"kind": "stairs", "step_width_m": 0.3, "step_height_m": 0.15}\'')
    add_condition_arguments(p)
    p.add_argument("--compare", nargs="+", metavar="JSON",
                   help="no episodes: put these --json results side by side in one table (written to "
                        "--out-dir/locomotion_conditions.md)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--json", help="also write the numbers to this JSON file")
    p.add_argument("--out-dir", default="out/bench", help="report folder (benchmarks: the checked-in tables)")


def controller_config(overrides: dict | str | None) -> MPCControllerConfig:
    """The default controller config with ``overrides`` (a dict or its JSON) applied; unknown fields
    are a :class:`ConfigError` that lists the allowed ones."""
    if overrides is None:
        return MPCControllerConfig()
    if isinstance(overrides, str):
        try:
            overrides = json.loads(overrides)
        except (ValueError, RecursionError) as exc:
            raise ConfigError(f"--controller must be a JSON object of MPCControllerConfig fields: {str(exc)[:120]}") from None
    if not isinstance(overrides, dict):
        raise ConfigError(f"--controller must be a JSON object, got {overrides!r}")
    over = dict(overrides)
    for cls, fields, what in ((MPCControllerConfig, over, "MPCControllerConfig"),
                              (MPCConfig, over.get("mpc") or {}, "MPCConfig (under \"mpc\")")):
        allowed = {f.name for f in dataclasses.fields(cls)}
        if not isinstance(fields, dict) or set(fields) - allowed:
            bad = sorted(set(fields) - allowed) if isinstance(fields, dict) else fields
            raise ConfigError(f"unknown {what} field(s) {bad}; allowed: {', '.join(sorted(allowed))}")
    def tuples(fields: dict) -> dict:       # JSON lists stand for the configs' tuple fields
        return {k: tuple(v) if isinstance(v, list) else v for k, v in fields.items()}

    over = tuples(over)
    if "mpc" in over:
        over["mpc"] = dataclasses.replace(MPCConfig(), **tuples(over["mpc"]))
    return dataclasses.replace(MPCControllerConfig(), **over)


def _one(job: tuple[str | dict, str, int, EpisodeConfig]) -> dict:
    spec, params, seed, cfg = job
    terrain = terrain_from_dict(spec) if isinstance(spec, dict) else get_terrain(spec, seed=seed)
    r = run_episode(terrain, resolve_params(params, benchmark_like(terrain)), seed, cfg)
    return r.summary()


def evaluate(terrains: list[str | dict], params: str, seeds: int, workers: int, first_seed: int = 0,
             controller: dict | str | None = None, episode: EpisodeConfig = EpisodeConfig()) -> dict[str, dict]:
    """``terrains``: benchmark names (drawn by each seed) or terrain dicts; ``controller``:
    MPCControllerConfig overrides (see :func:`controller_config`), checked before any episode runs;
    ``episode``: the sensing, model and randomisation of every episode."""
    cfg = dataclasses.replace(episode, crossing_steps=250,
                              controller=None if controller is None else controller_config(controller))
    jobs = [(t, params, s, cfg) for t in terrains for s in range(first_seed, first_seed + seeds)]
    with simulation_pool(workers) as pool:
        results = list(tqdm(pool.map(_one, jobs), total=len(jobs), desc="episodes", file=sys.stderr))
    table: dict[str, dict] = {}
    for i in range(len(terrains)):
        rows = results[i * seeds:(i + 1) * seeds]
        t = rows[0]["terrain"]
        table[t] = {m: float(np.mean([r[m] for r in rows])) for m in METRICS}
        table[t]["falls"] = sum(r["fell"] for r in rows)
        table[t]["crossed_edge"] = sum(r["crossed_edge"] and not r["fell"] for r in rows)
        table[t]["episodes"] = len(rows)
        table[t]["params"] = rows[0]["params"]
        table[t]["conditions"] = rows[0]["conditions"]
    return table


def markdown(table: dict[str, dict], params: str, command: str) -> str:
    c = next(iter(table.values()))["conditions"]
    lines = [f"# Locomotion benchmark: `{params}` parameters", "",
             f"Command: `{command}`", "",
             f"Ground {c['ground']}, state {c['state']}, model {c['model']}, "
             f"{'randomized dynamics' if c['randomize'] else 'nominal dynamics'}. Each seed draws the terrain "
             "(jittered treads, risers or slope; the uneven ground) and the start pose"
             + (" and the dynamics" if c["randomize"] else "") + ".", "",
             "Percent of the maximum episodic reward (250 steps at 50 Hz, v_x = 1.0 m/s), mean over seeds.", "",
             "| terrain | r_vxy | r_wz | r_cf | r_cv | falls | crossed to the edge, no fall |",
             "|---|---|---|---|---|---|---|"]
    for t, row in table.items():
        lines.append(f"| {t} | {row['r_vxy']:.2f} | {row['r_wz']:.2f} | {row['r_cf']:.2f} | {row['r_cv']:.2f} "
                     f"| {row['falls']}/{row['episodes']} | {row['crossed_edge']}/{row['episodes']} |")
    lines += ["", "Parameters per terrain:", ""]
    lines += [f"- {t}: `{json.dumps(row['params'])}`" for t, row in table.items()]
    return "\n".join(lines) + "\n"


def compare(paths: list[str]) -> str:
    """One Markdown table of several ``--json`` results side by side: r_vxy and falls per terrain and
    conditions."""
    runs = []
    for p in paths:
        try:
            runs.append(json.loads(Path(p).read_text()))
        except (OSError, json.JSONDecodeError) as exc:
            raise ConfigError(f"cannot read benchmark results {p}: {exc}") from None
    labels = []
    for run_ in runs:
        c = next(iter(run_.values())).get("conditions") if run_ else None
        if not c:
            raise ConfigError("a --compare file lacks the 'conditions' of its entries (made by an older version?)")
        labels.append(f"ground {c['ground']}, state {c['state']}" + (", randomized" if c["randomize"] else ""))
    terrains = list(dict.fromkeys(t for run_ in runs for t in run_))
    lines = ["# Locomotion: what perception costs and what it saves", "",
             "r_vxy (falls / episodes) per terrain; each column one `bench locomotion --json` run: "
             + ", ".join(f"`{p}`" for p in paths) + ".", "",
             "| terrain | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    for t in terrains:
        cells = [f"{r[t]['r_vxy']:.1f} ({r[t]['falls']}/{r[t]['episodes']})" if t in r else "-" for r in runs]
        lines.append(f"| {t} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    if args.compare:
        text = compare(args.compare)
        print(text)
        out = Path(args.out_dir) / "locomotion_conditions.md"
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text)
        return 0
    episode = episode_config(args)
    if args.terrain_json:
        terrains: list[str | dict] = [terrain_from_args(args).to_dict()]
    else:
        terrains = [t.strip() for t in args.terrains.split(",") if t.strip()]
        for t in terrains:
            get_terrain(t)          # validates names before any work starts
    for t in terrains:
        resolve_params(args.params, benchmark_like(terrain_from_dict(t) if isinstance(t, dict) else get_terrain(t)))
    if args.seeds < 1 or args.first_seed < 0:
        raise ConfigError(f"--seeds must be >= 1 and --first-seed >= 0, got {args.seeds} and {args.first_seed}")
    check_count(args.workers, "--workers", 1, 4096)
    check_seed(args.first_seed + args.seeds - 1, "--first-seed + --seeds - 1")
    check_output_dir(args.out_dir)
    if args.json:
        check_output_file(args.json, "--json", ".json")
    table = evaluate(terrains, args.params, args.seeds, args.workers, args.first_seed, args.controller, episode)
    command = "quadrupedgpt bench locomotion " + " ".join(shlex.quote(a) for a in sys.argv[3:])
    text = markdown(table, args.params, command.strip())
    print(text)
    label = args.params if args.params in ("expert", "fixed", "default") else "custom"
    label += "".join(f"_{x}" for x in (conditions_label(episode),) if x)
    if args.terrain_json:
        label += "_terrain"
    if args.controller is not None:
        label += "_controller"
    out = Path(args.out_dir) / f"locomotion_{label}.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    if args.json:
        Path(args.json).write_text(json.dumps(table, indent=2))
    return 0
