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
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from tqdm import tqdm

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.locomotion.episode import EpisodeConfig, run_episode
from quadrupedgpt.locomotion.mpc import MPCConfig
from quadrupedgpt.locomotion.mpc_controller import MPCControllerConfig
from quadrupedgpt.locomotion.presets import resolve_params
from quadrupedgpt.locomotion.rewards import METRICS
from quadrupedgpt.terrain import TERRAIN_NAMES, get_terrain


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--params", default="expert", help="expert, fixed, default, or a JSON object")
    p.add_argument("--seeds", type=int, default=10, help="episodes per terrain (default 10)")
    p.add_argument("--first-seed", type=int, default=0, help="seeds run from this one (default 0)")
    p.add_argument("--controller", metavar="JSON",
                   help="MPCControllerConfig fields to override, e.g. '{\"local_normal_m\": null}'")
    p.add_argument("--terrains", default=",".join(TERRAIN_NAMES), help="comma-separated terrain names")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--json", help="also write the numbers to this JSON file")
    p.add_argument("--out-dir", default="benchmarks")


def controller_config(overrides: dict | str | None) -> MPCControllerConfig:
    """The default controller config with ``overrides`` (a dict or its JSON) applied; unknown fields
    are a :class:`ConfigError` that lists the allowed ones."""
    if overrides is None:
        return MPCControllerConfig()
    if isinstance(overrides, str):
        try:
            overrides = json.loads(overrides)
        except json.JSONDecodeError as exc:
            raise ConfigError(f"--controller must be a JSON object of MPCControllerConfig fields: {exc}") from exc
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


def _one(job: tuple[str, str, int, MPCControllerConfig | None]) -> dict:
    terrain_name, params, seed, controller = job
    terrain = get_terrain(terrain_name, seed=seed)
    cfg = EpisodeConfig(crossing_steps=250, controller=controller)
    r = run_episode(terrain, resolve_params(params, terrain_name), seed, cfg)
    return r.summary()


def evaluate(terrains: list[str], params: str, seeds: int, workers: int, first_seed: int = 0,
             controller: dict | str | None = None) -> dict[str, dict]:
    """``controller``: MPCControllerConfig overrides (see :func:`controller_config`), checked before any
    episode runs."""
    cfg = None if controller is None else controller_config(controller)
    jobs = [(t, params, s, cfg) for t in terrains for s in range(first_seed, first_seed + seeds)]
    with ProcessPoolExecutor(max_workers=max(1, workers)) as pool:
        results = list(tqdm(pool.map(_one, jobs), total=len(jobs), desc="episodes", file=sys.stderr))
    table: dict[str, dict] = {}
    for t in terrains:
        rows = [r for r in results if r["terrain"] == t]
        table[t] = {m: float(np.mean([r[m] for r in rows])) for m in METRICS}
        table[t]["falls"] = sum(r["fell"] for r in rows)
        table[t]["crossed_edge"] = sum(r["crossed_edge"] and not r["fell"] for r in rows)
        table[t]["episodes"] = len(rows)
        table[t]["params"] = rows[0]["params"]
    return table


def markdown(table: dict[str, dict], params: str, command: str) -> str:
    lines = [f"# Locomotion benchmark: `{params}` parameters", "",
             f"Command: `{command}`", "",
             "Percent of the maximum episodic reward (250 steps at 50 Hz, v_x = 1.0 m/s), mean over seeds.", "",
             "| terrain | r_vxy | r_wz | r_cf | r_cv | falls | crossed to the edge, no fall |",
             "|---|---|---|---|---|---|---|"]
    for t, row in table.items():
        lines.append(f"| {t} | {row['r_vxy']:.2f} | {row['r_wz']:.2f} | {row['r_cf']:.2f} | {row['r_cv']:.2f} "
                     f"| {row['falls']}/{row['episodes']} | {row['crossed_edge']}/{row['episodes']} |")
    lines += ["", "Parameters per terrain:", ""]
    lines += [f"- {t}: `{json.dumps(row['params'])}`" for t, row in table.items()]
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    terrains = [t.strip() for t in args.terrains.split(",") if t.strip()]
    for t in terrains:
        get_terrain(t)          # validates names before any work starts
        resolve_params(args.params, t)
    if args.seeds < 1 or args.first_seed < 0:
        raise ConfigError(f"--seeds must be >= 1 and --first-seed >= 0, got {args.seeds} and {args.first_seed}")
    table = evaluate(terrains, args.params, args.seeds, args.workers, args.first_seed, args.controller)
    command = "quadrupedgpt bench locomotion " + " ".join(shlex.quote(a) for a in sys.argv[3:])
    text = markdown(table, args.params, command.strip())
    print(text)
    label = args.params if args.params in ("expert", "fixed", "default") else "custom"
    if args.controller is not None:
        label += "_controller"
    out = Path(args.out_dir) / f"locomotion_{label}.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    if args.json:
        Path(args.json).write_text(json.dumps(table, indent=2))
    return 0
