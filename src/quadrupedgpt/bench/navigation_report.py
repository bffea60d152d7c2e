"""Aggregate navigation episodes, draw the map/path pictures, record the video, write the Markdown."""

from __future__ import annotations

import platform
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from quadrupedgpt.navigation.config import NavConfig

_METRICS = ("success_rate", "spl", "hazard_time_s", "forbidden_time_s", "falls", "collisions", "path_cost",
            "path_length_m", "sim_time_s", "realtime_factor")


def aggregate(results: Sequence[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per strategy: success rate, mean SPL, mean hazardous / cost-1 time (s), total falls and
    collisions, mean path cost and length, mean episode time and real-time factor, endings."""
    out: dict[str, dict[str, Any]] = {}
    for strategy in dict.fromkeys(r["strategy"] for r in results):
        rs = [r for r in results if r["strategy"] == strategy]

        def mean(key: str, rs: list[dict[str, Any]] = rs) -> float:
            return float(np.mean([r[key] for r in rs]))

        endings: dict[str, int] = {}
        for r in rs:
            endings[r["ending"]] = endings.get(r["ending"], 0) + 1
        sim, wall = sum(r["sim_time_s"] for r in rs), sum(r["wall_total_s"] for r in rs)
        cpu = sum(r.get("cpu_s", 0.0) for r in rs)
        out[strategy] = {"episodes": len(rs), "success_rate": mean("success"), "spl": mean("spl"),
                         "hazard_time_s": mean("hazard_time_s"), "forbidden_time_s": mean("forbidden_time_s"),
                         "falls": int(sum(r["falls"] for r in rs)), "collisions": int(sum(r["collisions"] for r in rs)),
                         "path_cost": mean("path_cost"), "path_length_m": mean("path_length_m"),
                         "sim_time_s": mean("sim_time_s"), "realtime_factor": sim / wall if wall else 0.0,
                         "cpu_realtime_factor": sim / cpu if cpu else 0.0,
                         "endings": endings,
                         "by_kind": {k: float(np.mean([r["success"] for r in rs if r["kind"] == k]))
                                     for k in dict.fromkeys(r["kind"] for r in rs)}}
    return out


def _figure(path: Path, result: Any, title: str) -> Path:
    from quadrupedgpt.mapping.pictures import save_map_figure

    tr = np.array([[p[1], p[2]] for p in result.monitor.track.trajectory])
    g = result.loop.mapper.map.geometry
    step = result.outcome.last_step
    cost = step.cost_map.cost if step is not None and step.cost_map is not None else None
    return save_map_figure(path, result.loop.mapper.map, cost, g.world_to_rc(tr), title)


def pictures(out_dir: Path, config: NavConfig) -> dict[str, str]:
    """The chase video and map of benchmark episode 0 (cost map), and the maps of the paper's two
    fixed scenes under both strategies. Returns name -> file name."""
    from quadrupedgpt.bench.navigation_episode import run_world
    from quadrupedgpt.navigation import scenarios
    from quadrupedgpt.world.build import World

    media: dict[str, str] = {}
    ep = scenarios.benchmark_episode(0)
    res, _ = run_world(World(ep.spec), ep.instruction, "costmap", config, video=out_dir / "navigation_episode0.mp4")
    media["video"] = "navigation_episode0.mp4"
    media["episode0"] = _figure(out_dir / "navigation_episode0.png", res, f"episode 0: {ep.instruction}").name
    for world, instr in ((scenarios.lawn_behind_stairs(), "reach the lawn by bypassing the stairs"),
                         (scenarios.table_behind_gravel(), "safely find the table")):
        for strategy in ("costmap", "nocost"):
            res, s = run_world(World(world), instr, strategy, config)
            name = f"navigation_{world.name}_{strategy}.png"
            _figure(out_dir / name, res, f"{instr} ({strategy}): {s['ending']}, "
                    f"{s['hazard_time_s']:.1f} s on hazards")
            media[f"{world.name}_{strategy}"] = name
    return media


def _one_strategy(args: dict[str, Any]) -> str | None:
    """The strategy a run was limited to (None: both)."""
    strategy = args.get("strategy") or "both"
    return None if strategy == "both" else strategy


def _variant(args: dict[str, Any]) -> tuple[str, str]:
    ground = "blind" if args.get("blind") else args.get("ground") or "perceived"
    return ground, args.get("state") or "estimated"


def output_stem(args: dict[str, Any]) -> str:
    """File name stem of a run: ``navigation`` for the default (both strategies, the perceived map and
    the estimated state), with ``_blind`` / ``_ground-truth``, ``_state-truth`` and ``_<strategy>`` for
    the variants, so a variant never overwrites the default's files."""
    strategy = _one_strategy(args)
    ground, state = _variant(args)
    return ("navigation" + ("_blind" if ground == "blind" else f"_ground-{ground}" if ground != "perceived" else "")
            + (f"_state-{state}" if state != "estimated" else "") + (f"_{strategy}" if strategy else ""))


def command_line(args: dict[str, Any]) -> str:
    """The ``bench navigation`` command that reproduces a run (its non-default options)."""
    parts = ["quadrupedgpt bench navigation"]
    if (strategy := _one_strategy(args)) is not None:
        parts.append(f"--strategy {strategy}")
    parts.append(f"--worlds {args.get('worlds')}")
    if args.get("seed0"):
        parts.append(f"--seed0 {args['seed0']}")
    parts.append(f"--workers {args.get('workers')}")
    if args.get("timeout_s") not in (None, 60.0):
        parts.append(f"--timeout-s {args['timeout_s']}")
    ground, state = _variant(args)
    if ground != "perceived":
        parts.append(f"--ground {ground}")
    if state != "estimated":
        parts.append(f"--state {state}")
    if args.get("gaits") == "lss":
        parts.append("--gaits lss")
    return " ".join(parts)


def write_markdown(path: Path, summary: dict[str, dict[str, Any]], results: Sequence[dict[str, Any]],
                   media: dict[str, str], args: dict[str, Any]) -> Path:
    strategy = _one_strategy(args)
    ground, state = _variant(args)
    variant = ", ".join(({"perceived": [], "blind": ["blind controller (no height map)"],
                          "truth": ["the world's own heights as the controller's ground"]}[ground])
                        + ([] if state == "estimated" else ["the simulator's exact state"])
                        + ([f"{strategy} strategy only"] if strategy else []))
    lines = ["# Navigation benchmark: navigate_to in closed loop" + (f", {variant}" if variant else ""), "",
             (f"Command: `{command_line(args)}`. Oracle segmenter, offline "
              f"reasoner, {'LSS decisions' if args.get('gaits') == 'lss' else 'expert gait presets'} per terrain, head camera 160x120 at 5 Hz, commands at 50 Hz, "
              f"ground {ground}, state {state} (the controller's and the mapper's; judges read the simulator), "
              f"MPC at 200 Hz physics; timeout {args.get('timeout_s')} s. Machine: {platform.machine()}, "
              f"{args.get('workers')} worker process(es) on a shared machine. Real-time factor: simulated "
              "time over wall time, everything included (rendering, mapping, planning, control, physics); "
              "CPU real-time factor: simulated time over the episode process's CPU time, i.e. the speed on "
              "one free core."), "",
             ("| strategy | episodes | success | SPL | hazard time (s) | cost-1 time (s) | falls | collisions "
              "| path cost | path length (m) | episode (s) | real-time factor | CPU real-time factor |"), "|" + "---|" * 13]
    for s, m in summary.items():
        lines.append(f"| {s} | {m['episodes']} | {100 * m['success_rate']:.0f} % | {m['spl']:.2f} | "
                     f"{m['hazard_time_s']:.2f} | {m['forbidden_time_s']:.2f} | {m['falls']} | {m['collisions']} | "
                     f"{m['path_cost']:.2f} | {m['path_length_m']:.2f} | {m['sim_time_s']:.1f} | "
                     f"{m['realtime_factor']:.2f}x | {m['cpu_realtime_factor']:.2f}x |")
    lines += ["", "Success by instruction kind and endings:", ""]
    for s, m in summary.items():
        kinds = ", ".join(f"{k} {100 * v:.0f} %" for k, v in m["by_kind"].items())
        ends = ", ".join(f"{k} {v}" for k, v in m["endings"].items())
        lines.append(f"- **{s}**: {kinds}; endings: {ends}")
    lines += ["", ("Hazard time: seconds with the base over a category the instruction's cost table puts at "
                   ">= 0.5 (the same table for both strategies); cost-1 time: over a category at cost 1. Path "
                   "cost: the integral of that cost along the walked path. SPL: success x shortest feasible "
                   "length / max(walked, shortest), the shortest ignoring terrain."), "", "## Episodes", "",
              "| seed | strategy | instruction | ending | success | hazard (s) | falls | time (s) |", "|" + "---|" * 8]
    for r in results:
        lines.append(f"| {r['seed']} | {r['strategy']} | {r['instruction']} | {r['ending']} | {r['success']} | "
                     f"{r['hazard_time_s']:.2f} | {r['falls']} | {r['sim_time_s']:.1f} |")
    if media:
        lines += ["", "## Pictures", ""] + [f"- `{k}`: [{v}]({v})" for k, v in media.items()]
    path.write_text("\n".join(lines) + "\n")
    return path
