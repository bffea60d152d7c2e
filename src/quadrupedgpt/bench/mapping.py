"""``quadrupedgpt bench mapping``: the 2D instance map against ground truth on generated worlds.

Per world (``generated`` seeds ``--seed0`` ...): the head camera (0.34 m, 15 degrees down) tours the
free spots of the room and then circles every object (:func:`~quadrupedgpt.world.poses.scripted_poses`), the oracle segmenter names
every category in the world except floor and wall, and the :class:`~quadrupedgpt.mapping.mapper.Mapper`
fuses each frame. Scored (see :mod:`quadrupedgpt.bench.mapping_metrics`): ground-truth instances seen
in at least ``--min-pixels`` pixels of some frame. Targets (objects larger than 0.3 m): per-category
footprint IoU >= 0.8, count exact for >= 90 % of instances, median centroid error <= 10 cm; and bad
input (NaN or empty depth, unknown category names, a pose off the map) answered clearly.
Writes ``<out-dir>/mapping.md`` (``mapping_noise.md`` with ``--noise``) and, with ``--json``, every
number and per-instance row.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from quadrupedgpt.bench.mapping_metrics import IGNORED, InstanceScore, score_world
from quadrupedgpt.bench.mapping_report import TARGETS, check_bad_input, render_markdown, summarise
from quadrupedgpt.outputs import check_count, check_output_dir, check_output_file, check_seed


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--worlds", type=int, default=20, help="number of generated worlds")
    p.add_argument("--seed0", type=int, default=0, help="seed of the first world")
    p.add_argument("--max-spots", type=int, default=8, help="camera spots per world (8 headings each)")
    p.add_argument("--no-orbit", action="store_true", help="do not circle the objects after the tour")
    p.add_argument("--width", type=int, default=320)
    p.add_argument("--height", type=int, default=240)
    p.add_argument("--noise", action="store_true", help="D435i-like depth noise")
    p.add_argument("--min-pixels", type=int, default=50, help="pixels for a ground-truth instance to count as seen")
    p.add_argument("--json", type=Path, default=None, help="also write all results as JSON here")
    p.add_argument("--out-dir", type=Path, default=Path("out/bench"), help="report folder (benchmarks: the checked-in tables)")


def map_world(seed: int, args: argparse.Namespace) -> tuple[list[InstanceScore], int, dict]:
    """Tour one generated world; returns its scores, spurious instances and timings (s per frame)."""
    from quadrupedgpt.mapping.mapper import Mapper, robot_pose_from_camera
    from quadrupedgpt.perception.camera import Camera, DepthModel
    from quadrupedgpt.perception.oracle import OracleSegmenter
    from quadrupedgpt.world.poses import scripted_poses
    from quadrupedgpt.world.scenarios import make_world

    world = make_world("generated", seed)
    model = world.build()
    poses = scripted_poses(world, max_spots=args.max_spots, orbit=not args.no_orbit)
    names = sorted({i.category for i in world.instances.values()} - IGNORED)
    mapper = Mapper.at_start(robot_pose_from_camera(poses[0]))
    oracle = OracleSegmenter()
    pixels: dict[int, int] = {}
    times = {"render": [], "segment": [], "update": []}
    with Camera(model, world.label_table(model), width=args.width, height=args.height,
                depth=DepthModel(noise=args.noise), seed=seed) as cam:
        for pose in poses:
            t0 = time.perf_counter()
            frame = cam.render(cam_to_world=pose)
            t1 = time.perf_counter()
            masks = oracle.segment(frame, names)
            t2 = time.perf_counter()
            mapper.update(frame, masks)
            t3 = time.perf_counter()
            for k, dt in zip(times, (t1 - t0, t2 - t1, t3 - t2), strict=True):
                times[k].append(dt)
            ids, counts = np.unique(frame.seg_ids, return_counts=True)
            for u, n in zip(ids.tolist(), counts.tolist(), strict=True):
                pixels[u] = max(pixels.get(u, 0), n)
    seen = {u for u, n in pixels.items() if u in world.instances and n >= args.min_pixels}
    geometry = mapper.map.geometry
    scores, spurious = score_world(world, geometry, mapper.memory.instances, seen, geometry.cell_centres())
    unseen = len([u for u, i in world.instances.items() if i.category not in IGNORED and u not in seen])
    return scores, spurious, {**times, "frames": len(poses), "unseen": unseen}


def run(args: argparse.Namespace) -> int:
    check_count(args.worlds, "--worlds", 1, 10_000)
    check_seed(args.seed0, "--seed0")
    check_count(args.max_spots, "--max-spots", 1, 1000)
    check_count(args.width, "--width", 16, 4096)
    check_count(args.height, "--height", 16, 4096)
    check_count(args.min_pixels, "--min-pixels", 0)
    check_output_dir(args.out_dir)
    if args.json:
        check_output_file(args.json, "--json", ".json")
    from tqdm import tqdm

    scores: list[InstanceScore] = []
    spurious = unseen = frames = 0
    times: dict[str, list[float]] = {"render": [], "segment": [], "update": []}
    for seed in tqdm(range(args.seed0, args.seed0 + args.worlds), desc="worlds", unit="world"):
        s, n_spurious, t = map_world(seed, args)
        scores += s
        spurious += n_spurious
        unseen += t["unseen"]
        frames += t["frames"]
        for k in times:
            times[k] += t[k]
    bad_input = check_bad_input()
    summary = summarise(scores, spurious, unseen, frames, times, bad_input)
    command = (f"quadrupedgpt bench mapping --worlds {args.worlds} --seed0 {args.seed0} --max-spots "
               f"{args.max_spots} --width {args.width} --height {args.height}" + (" --noise" if args.noise else "")
               + (" --no-orbit" if args.no_orbit else ""))
    text = render_markdown(summary, command)
    print(text)
    args.out_dir.mkdir(parents=True, exist_ok=True)
    (args.out_dir / ("mapping_noise.md" if args.noise else "mapping.md")).write_text(text)
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"command": command, "targets": TARGETS, **summary,
                                         "instances": [s.as_dict() for s in scores]}, indent=1))
    return 0 if summary["pass"] else 1
