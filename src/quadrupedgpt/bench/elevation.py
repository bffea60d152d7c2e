"""The elevation map while the Go2 walks on its own senses: map quality against the true terrain, and
the controller on the map against the controller on the true heights.

Each episode is :func:`~quadrupedgpt.locomotion.episode.run_episode` with the expert preset and the
episode's own senses (:class:`~quadrupedgpt.estimation.senses.RobotSenses`: the estimated state, the
map fused from the head's depth camera at 20 Hz at the *estimated* base pose, the feet in contact).
After each fused depth frame the map's quality (:func:`map_quality`) is taken against the true
heights at the same coordinates: the map lives in the odometry frame, so its error includes the
estimator's drift (centimetres over a 5 s episode), as the controller sees it.

:func:`compare` runs each seed three ways, the state estimated in all three: on the true heights
(``--ground truth``), on the *oracle grid* (the true heights sampled at the centres of 4 cm cells and
read through the map's own bilinear query: what a perfect map of that cell would give; a control for
how much the controller minds a map's discretisation alone), and on the map (the default).

    python -m quadrupedgpt.bench.elevation --seeds 10 --out benchmarks/elevation.md
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from quadrupedgpt.estimation.elevation_mapper import ElevationMapperConfig
from quadrupedgpt.estimation.elevation_metrics import map_quality
from quadrupedgpt.estimation.elevation_query import bilinear
from quadrupedgpt.estimation.senses import RobotSenses, SensingConfig
from quadrupedgpt.locomotion.episode import EpisodeConfig, EpisodeResult, run_episode
from quadrupedgpt.locomotion.mpc_controller import MPCController
from quadrupedgpt.locomotion.presets import resolve_params
from quadrupedgpt.robot.sim import SimGo2, build_model
from quadrupedgpt.terrain import get_terrain

TERRAINS = ("flat", "upward_stairs", "downward_stairs", "uneven_ground", "downhill_slope", "uphill_slope")


@dataclass(frozen=True)
class MappedRunConfig:
    mapper: ElevationMapperConfig = field(default_factory=ElevationMapperConfig)
    depth_hz: float = 20.0
    state: str = "estimated"        # the controller's and the map's base state (truth: an ablation)


@dataclass
class MappedRun:
    episode: EpisodeResult
    quality: dict[str, float]       # frame means of MapQuality's fields
    fuse_ms: list[float]            # per depth frame: map update (move, fuse) in ms
    empty_frames: int
    frames: list = field(default_factory=list)   # (time, base xy, MapQuality) per frame


def run_mapped_episode(terrain_name: str, seed: int, config: MappedRunConfig = MappedRunConfig(),
                       on_frame=None) -> MappedRun:
    """One expert-preset episode on the robot's own map (see the module docstring);
    ``on_frame(sim, mapper, terrain)`` is called after each fused frame (pictures, traces)."""
    terrain = get_terrain(terrain_name, seed=seed)
    params = resolve_params("expert", terrain_name)
    sensing = SensingConfig(mapper=config.mapper, depth_hz=config.depth_hz, state=config.state)
    held: dict = {}
    fuse_ms, frames = [], []

    def hold(senses: RobotSenses) -> None:
        mapper = senses.mapper
        fuse = mapper.add_depth

        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            out = fuse(*args, **kwargs)
            fuse_ms.append((time.perf_counter() - t0) * 1e3)
            return out

        mapper.add_depth = timed
        held.update(senses=senses, frames=0)

    def on_step(sim: SimGo2) -> None:
        if len(fuse_ms) == held["frames"]:
            return
        held["frames"] = len(fuse_ms)
        senses, state = held["senses"], sim.state()
        q = map_quality(senses.mapper.map, terrain.height_at, state.base_pos[:2], state.foot_pos[:, :2])
        frames.append((sim.time_s, state.base_pos[:2].copy(), q))
        if on_frame is not None:
            on_frame(sim, senses.mapper, terrain)

    episode = run_episode(terrain, params, seed=seed, config=EpisodeConfig(sensing=sensing),
                          on_control_step=on_step, on_senses=hold)
    keys = frames[0][2].as_dict().keys() if frames else []
    quality = {k: float(np.nanmean([f[2].as_dict()[k] for f in frames])) for k in keys}
    return MappedRun(episode, quality, fuse_ms, held["senses"].mapper.map.frames_empty, frames)


def oracle_grid(terrain, cell_m: float = 0.04, half_size_m: float = 6.0):
    """The control: the terrain's true heights at the centres of a world-aligned grid of ``cell_m``
    cells, read through the map's own bilinear query (what a perfect map of that cell would say)."""
    n = round(2 * half_size_m / cell_m)
    origin = -(n // 2)
    c = (origin + np.arange(n) + 0.5) * cell_m
    grid = np.asarray(terrain.height_at(c[None, :], c[:, None]), dtype=float)
    return lambda x, y: bilinear(grid, (origin, origin), cell_m, x, y)


def compare(name: str, seed: int) -> dict:
    """One seed three ways (the state estimated): on the true heights, the oracle grid, the map."""
    params = resolve_params("expert", name)
    terrain = get_terrain(name, seed=seed)
    truth = run_episode(terrain, params, seed=seed, config=EpisodeConfig(sensing=SensingConfig(ground="truth")))
    grid = oracle_grid(terrain)
    damping = SimGo2(build_model(terrain)).joint_damping
    oracle = run_episode(terrain, params, seed=seed, config=EpisodeConfig(sensing=SensingConfig(ground="blind")),
                         controller_factory=lambda _: MPCController(ground_height=grid, joint_damping=damping))
    run = run_mapped_episode(name, seed)
    row = {"terrain": name, "seed": seed}
    for arm, e in (("truth", truth), ("oracle", oracle), ("map", run.episode)):
        row[f"{arm}_r_vxy"], row[f"{arm}_fell"], row[f"{arm}_steps"] = e.metrics["r_vxy"], e.fell, e.steps
    row.update({k: run.quality[k] for k in ("rmse_m", "p95_abs_m", "observed_share", "feet_observed_share")})
    row["fuse_ms"] = float(np.median(run.fuse_ms))
    return row


def report(rows: list[dict]) -> str:
    """Markdown: per terrain the mean r_vxy and falls of each arm, the map's quality; then per seed."""
    head = ("| terrain | seeds | r_vxy truth | falls | r_vxy oracle grid | falls | r_vxy map | falls | "
            "RMSE m | p95 m | observed (1.5 m) | feet observed |")
    out = [head, "|---" * 12 + "|"]
    for name in dict.fromkeys(r["terrain"] for r in rows):
        rs = [r for r in rows if r["terrain"] == name]
        cells = [f"{np.mean([r[a + '_r_vxy'] for r in rs]):.1f} | {sum(r[a + '_fell'] for r in rs)}"
                 for a in ("truth", "oracle", "map")]
        q = [f"{np.mean([r[k] for r in rs]):.{d}f}" for k, d in
             (("rmse_m", 4), ("p95_abs_m", 4), ("observed_share", 2), ("feet_observed_share", 2))]
        out.append(f"| {name} | {len(rs)} | " + " | ".join(cells + q) + " |")
    out += ["", "| terrain | seed | truth | oracle | map | map fell at step |", "|---|---|---|---|---|---|"]
    for r in rows:
        arms = [f"{r[a + '_r_vxy']:.1f}{' (fell)' if r[a + '_fell'] else ''}" for a in ("truth", "oracle", "map")]
        out.append(f"| {r['terrain']} | {r['seed']} | " + " | ".join(arms) +
                   f" | {r['map_steps'] if r['map_fell'] else ''} |")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--terrains", default=",".join(TERRAINS))
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--first-seed", type=int, default=0)
    p.add_argument("--out", default=None, help="write the Markdown tables here")
    args = p.parse_args(argv)
    rows = []
    for name in args.terrains.split(","):
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            rows.append(compare(name, seed))
            print({k: (round(v, 3) if isinstance(v, float) else v) for k, v in rows[-1].items()}, flush=True)
    cmd = ("python -m quadrupedgpt.bench.elevation --terrains " + args.terrains +
           f" --seeds {args.seeds} --first-seed {args.first_seed}")
    text = ("# Elevation map from the head's depth camera: the controller on the true heights, the oracle "
            f"grid and the map\n\nCommand: `{cmd}`\n\nExpert presets; the state estimated in every arm, the map "
            "fused at the estimated base pose; RMSE and shares are means over each episode's depth frames "
            "(the map's error includes the estimator's drift).\n\n" + report(rows))
    print(text)
    if args.out:
        Path(args.out).write_text(text)


if __name__ == "__main__":
    main()
