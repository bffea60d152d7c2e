"""``quadrupedgpt bench planning``: path cost and length against the optimum, time per plan over a
20 m x 20 m map (400 x 400 cells), time per map update of a 320 x 240 frame, one Navigator step, and
the pictures of a mapped room under a "safe" and a "hurry" cost table.

The optimum is analytic where the scene has one (straight lines, a wall corner: visibility graph),
else the reference Dijkstra over 48 move directions (:mod:`quadrupedgpt.planning.reference`, within
about 1 % of the continuous optimum). Timings run pinned to one CPU core (``--cores 0`` to leave the
affinity alone); the median of ``--repeats`` runs is reported. Results go to
``benchmarks/planning.md`` and, with ``--json``, to a JSON file.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import time
from pathlib import Path

import mujoco
import numpy as np

from quadrupedgpt.bench.planning_explore import explore_markdown, explore_rows
from quadrupedgpt.bench.planning_rendered import SCENES, scene_rows
from quadrupedgpt.bench.planning_scenes import GEOMETRY, grid_scenes, room_poses, room_world
from quadrupedgpt.errors import QuadrupedGPTError
from quadrupedgpt.mapping.geometry import Pose2D
from quadrupedgpt.mapping.gridworld import look_pose
from quadrupedgpt.mapping.mapper import Mapper
from quadrupedgpt.mapping.pictures import save_map_figure
from quadrupedgpt.outputs import check_count, check_output_dir, check_output_file
from quadrupedgpt.perception.frame import CameraIntrinsics
from quadrupedgpt.planning.costmap import from_grid
from quadrupedgpt.planning.fmm import speed_from_cost
from quadrupedgpt.planning.navigator import NavGoal, Navigator
from quadrupedgpt.planning.planner import FMMPlanner
from quadrupedgpt.planning.reference import reference_path

SAFE = {"stairs": 1.0, "gravel": 0.7, "grass": 0.5, "mattress": 1.0, "sofa": 1.0, "table": 1.0, "ball": 1.0}
HURRY = {**SAFE, "stairs": 0.1, "gravel": 0.3}


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--repeats", type=int, default=7, help="timed runs per plan (median reported)")
    p.add_argument("--cores", type=int, default=1, help="pin to this many CPU cores (0: leave as is)")
    p.add_argument("--json", help="also write the numbers to this JSON file")
    p.add_argument("--out-dir", default="out/bench", help="report folder (benchmarks: the checked-in tables)")


def _timed_ms(fn, repeats: int) -> tuple[float, float, object]:
    """(median ms, min ms, last result) over ``repeats`` calls; the min is the least disturbed run on
    a shared machine."""
    out, times = None, []
    for _ in range(max(1, repeats)):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return 1e3 * float(np.median(times)), 1e3 * float(np.min(times)), out


def plan_rows(repeats: int) -> list[dict]:
    planner, rows = FMMPlanner(), []
    for sc in grid_scenes():
        cm = from_grid(sc.cost, GEOMETRY, sc.radius_m)
        ms, ms_min, plan = _timed_ms(lambda cm=cm, sc=sc: planner.plan_to_point(cm, sc.start, sc.goal),
                                     repeats)
        w = 1.0 / speed_from_cost(cm.cost)
        w[cm.impassable] = np.inf
        s = GEOMETRY.cell_size_m
        cells = [tuple(GEOMETRY.world_to_cell(np.array(p))) for p in (sc.start, sc.goal)]
        ref_cost, ref_cells = reference_path(w, cells[0], cells[1])
        ref_len = float(np.hypot(*np.diff(ref_cells, axis=0).T).sum()) * s
        opt_len = sc.optimum_m if sc.optimum_m is not None else ref_len
        opt_cost = ref_cost * s if sc.optimum_m is None else sc.optimum_m
        rows.append({"scene": sc.name, "note": sc.note, "plan_ms": ms, "plan_ms_min": ms_min,
                     "length_m": plan.length_m,
                     "optimum_length_m": opt_len, "cost_m": plan.cost_m, "optimum_cost_m": opt_cost,
                     "cost_ratio": plan.cost_m / opt_cost,
                     "optimum": "analytic" if sc.optimum_m else "reference"})
    return rows


def map_rows(repeats: int, out_dir: Path) -> dict:
    world, intr = room_world(), CameraIntrinsics.from_fov(320, 240, 58)
    frames = [(p, world.render(intr, look_pose(p.x, p.y, p.yaw, 0.45, 0.35))) for p in room_poses()]
    masked = [(p, f, *world.masks(f)) for p, f in frames]
    mapper = Mapper.at_start(Pose2D(0.0, 0.0, 0.0))
    times, again = [], []
    for p, f, masks, attrs in masked:
        t = time.perf_counter()
        mapper.update(f, masks, robot_pose=p, attributes=attrs)
        times.append(time.perf_counter() - t)
        # the same frame fused again (a robot standing still): the least disturbed of a few runs
        again.append(_timed_ms(lambda f=f, m=masks, p=p, a=attrs: mapper.update(f, m, p, a), 3)[1])
    nav = Navigator(mapper.map, mapper.memory)
    nav.set_goal(NavGoal("ball"))
    start = Pose2D(-5.0, 0.0, 0.0)
    out = {"frames": len(times), "update_ms_median": 1e3 * float(np.median(times)),
           "update_ms_p90": 1e3 * float(np.percentile(times, 90)),
           "update_ms_min": 1e3 * float(np.min(times)),
           "update_ms_median_of_per_frame_min": float(np.median(again)), "instances": len(mapper.memory)}
    for name, table in (("safe", SAFE), ("hurry", HURRY)):
        ms, ms_min, step = _timed_ms(lambda table=table: nav.step(start, table), repeats)
        out[f"navigator_step_ms_{name}"], out[f"navigator_step_ms_min_{name}"] = ms, ms_min
        out[f"path_length_m_{name}"] = step.plan.length_m if step.plan else None
        if step.plan is not None:
            listed = ", ".join(f"{k} {v:g}" for k, v in table.items() if k != "ball")
            save_map_figure(out_dir / f"planning_room_{name}.png", mapper.map, step.cost_map.cost,
                            step.plan.path_rc, title=f"'{name}' costs: {listed}")
    nav.set_goal(NavGoal("cabinet"))   # not in the room: the frontier branch
    out["navigator_step_ms_explore"], out["navigator_step_ms_min_explore"], _ = _timed_ms(
        lambda: nav.step(start, SAFE), repeats)
    return out


def _table(d: dict) -> list[str]:
    return ["| quantity | value |", "|---|---:|"] + [
        f"| {k} | {v:.2f} |" if isinstance(v, float) else f"| {k} | {v} |" for k, v in d.items()]


def markdown(rows: list[dict], maps: dict, rendered: dict[str, dict], command: str, cores: str,
             load: str) -> str:
    head = (f"CPU affinity: {cores}; load average at the start {load}. Map 400 x 400 cells of 5 cm "
            "(20 m x 20 m); times are the median and the minimum of the repeats.")
    lines = ["# Planning benchmark", "", f"Command: `{command}`", "", head, "",
             ("| scene | plan ms (median / min) | length m | optimum length m | cost | optimum cost "
              "| cost / optimum | optimum |"),
             "|---|---:|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        lines.append(f"| {r['scene']} | {r['plan_ms']:.1f} / {r['plan_ms_min']:.1f} | {r['length_m']:.3f} "
                     f"| {r['optimum_length_m']:.3f} | {r['cost_m']:.3f} | {r['optimum_cost_m']:.3f} "
                     f"| {r['cost_ratio']:.4f} | {r['optimum']} |")
    note = ("Cost = weighted length ∫ ds / (1 - c) in m; 'reference' = 48-direction Dijkstra (about 1 % "
            "above the continuous optimum, so a ratio slightly below 1 is possible).")
    worst_plan = max(r["plan_ms"] for r in rows)
    update = maps["update_ms_median"]
    verdict = (f"Targets (issue 4): a map update per 320 x 240 frame <= 20 ms (median here {update:.1f} ms: "
               f"{'met' if update <= 20 else 'missed'}); one plan over 20 m x 20 m <= 100 ms (slowest "
               f"scene's median {worst_plan:.1f} ms: {'met' if worst_plan <= 100 else 'missed'}).")
    lines += ["", note, "", verdict, "",
              "## Map update and navigator (ray-cast room, 320 x 240 frames, oracle masks)", ""]
    lines += _table(maps)
    for world, numbers in rendered.items():
        lines += ["", f"## Rendered world `{world}` (MuJoCo camera 320 x 240, oracle masks)", ""]
        lines += _table(numbers)
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    check_count(args.repeats, "--repeats", 1, 1000)
    check_count(args.cores, "--cores", 0, 4096)
    check_output_dir(args.out_dir)
    if args.json:
        check_output_file(args.json, "--json", ".json")
    cores = "unchanged"
    if args.cores > 0 and hasattr(os, "sched_setaffinity"):
        allowed = sorted(os.sched_getaffinity(0))[: args.cores]
        os.sched_setaffinity(0, allowed)
        cores = f"pinned to core(s) {allowed}"
    load = " / ".join(f"{v:.2f}" for v in os.getloadavg()) + f" on {os.cpu_count()} CPUs"
    out_dir = Path(args.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = plan_rows(args.repeats)
    maps = map_rows(args.repeats, out_dir)
    rendered: dict[str, dict] = {}
    try:
        explored = explore_rows()
    except (QuadrupedGPTError, mujoco.FatalError) as exc:
        explored = {"skipped": {"reason": f"{type(exc).__name__}: {exc}"}}
    for scene in SCENES:
        try:
            rendered[scene.world] = scene_rows(scene, out_dir)
        except (QuadrupedGPTError, mujoco.FatalError) as exc:   # no GL context here: say so in the report
            rendered[scene.world] = {"skipped": f"{type(exc).__name__}: {exc}"}
    command = (f"quadrupedgpt bench planning --repeats {args.repeats} --cores {args.cores} "
               f"--out-dir {shlex.quote(str(args.out_dir))}")
    if args.json:
        command += f" --json {shlex.quote(args.json)}"
    text = markdown(rows, maps, rendered, command, cores, load) + explore_markdown(explored)
    (out_dir / "planning.md").write_text(text)
    print(text)
    if args.json:
        numbers = {"plans": rows, "mapping": maps, "rendered": rendered, "exploration": explored,
                   "cores": cores, "load": load}
        Path(args.json).write_text(json.dumps(numbers, indent=2))
    return 0
