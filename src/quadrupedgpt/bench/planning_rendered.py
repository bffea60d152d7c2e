"""The paper's safe-detour-versus-shortest-path scenario on a rendered MuJoCo world (``stairs_detour``):
scripted head-camera poses, oracle masks, the mapper, then the navigator to the red ball under a
"safe" (stairs cost 1) and a "hurry" (stairs cost 0.1) cost table. Part of ``bench planning``."""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np

from quadrupedgpt.mapping.geometry import Pose2D
from quadrupedgpt.mapping.mapper import Mapper
from quadrupedgpt.mapping.pictures import save_map_figure
from quadrupedgpt.planning.navigator import NavGoal, Navigator

TABLES = {"safe": {"stairs": 1.0, "wall": 1.0}, "hurry": {"stairs": 0.1, "wall": 1.0}}
NAMES = ["stairs", "ball", "box", "plant", "cabinet", "wall"]


def stairs_detour_rows(out_dir: Path, width: int = 320, height: int = 240) -> dict:
    """Map the world from scripted poses, plan with both tables, write two pictures; numbers back."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    from quadrupedgpt.perception.camera import Camera
    from quadrupedgpt.perception.oracle import OracleSegmenter
    from quadrupedgpt.world.poses import scripted_poses
    from quadrupedgpt.world.scenarios import make_world

    world = make_world("stairs_detour")
    model = world.build()
    x, y, yaw = world.spec.markers["start"]
    start = Pose2D(x, y, yaw)
    mapper, seg, times = Mapper.at_start(start), OracleSegmenter(), []
    with Camera(model, world.label_table(model), width=width, height=height) as cam:
        for T in scripted_poses(world, spacing_m=2.5, n_yaw=6, height_m=0.5, pitch_down_deg=20):
            frame = cam.render(cam_to_world=T)
            masks = seg.segment(frame, NAMES)
            t = time.perf_counter()
            mapper.update(frame, masks)
            times.append(time.perf_counter() - t)
    nav = Navigator(mapper.map, mapper.memory)
    nav.set_goal(NavGoal("ball"))
    out: dict = {"frames": len(times), "update_ms_median": 1e3 * float(np.median(times)),
                 "update_ms_min": 1e3 * float(np.min(times))}
    [stairs] = world.footprints("stairs").values()
    for name, table in TABLES.items():
        step = nav.step(start, table)
        out[f"status_{name}"] = step.status.value
        if step.plan is None:
            continue
        P = step.plan.path_xy
        dense = np.vstack([a + np.outer(np.linspace(0, 1, 100, endpoint=False), b - a)
                           for a, b in zip(P[:-1], P[1:])])
        out[f"path_length_m_{name}"] = step.plan.length_m
        out[f"path_fraction_on_stairs_{name}"] = float(stairs.contains(dense).mean())
        listed = ", ".join(f"{k} {v:g}" for k, v in table.items())
        save_map_figure(out_dir / f"planning_stairs_detour_{name}.png", mapper.map, step.cost_map.cost,
                        step.plan.path_rc, title=f"stairs_detour (rendered), '{name}' costs: {listed}")
    return out
