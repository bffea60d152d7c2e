"""The paper's planning scenarios on rendered MuJoCo worlds, part of ``bench planning``: scripted
head-camera poses, oracle masks (one detection per visible instance, its colour from the labels), the
mapper, then the navigator under two cost tables.

* ``stairs_detour``: the red ball behind a stair hump; "safe" (stairs 1) detours, "hurry" (stairs 0.1)
  crosses.
* ``bed_grass_clothes``: the example task, "walk through the bed and grass, find the blue clothes";
  "common sense" (bed 1, grass 0.5) goes round the bed, "through" (bed 0, grass 0) crosses both.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from quadrupedgpt.mapping.detections import Detection
from quadrupedgpt.mapping.geometry import Pose2D
from quadrupedgpt.mapping.mapper import Mapper
from quadrupedgpt.mapping.pictures import save_map_figure
from quadrupedgpt.planning.navigator import NavGoal, Navigator

_FURNITURE = {"sofa": 1.0, "table": 1.0, "chair": 1.0, "plant": 1.0, "cabinet": 1.0, "wall": 1.0, "box": 1.0}


@dataclass(frozen=True)
class RenderedScene:
    world: str
    names: tuple[str, ...]
    goal: NavGoal
    tables: dict[str, dict[str, float]]
    report: tuple[str, ...]          # footprints whose share of each path is reported


SCENES = (
    RenderedScene("stairs_detour", ("stairs", "ball", "box", "plant", "cabinet", "wall"), NavGoal("ball"),
                  {"safe": {**_FURNITURE, "stairs": 1.0}, "hurry": {**_FURNITURE, "stairs": 0.1}},
                  ("stairs",)),
    RenderedScene("bed_grass_clothes",
                  ("bed", "grass", "clothes", "sofa", "table", "chair", "plant", "cabinet", "wall"),
                  NavGoal("clothes", {"colour": "blue"}),
                  {"common_sense": {**_FURNITURE, "bed": 1.0, "grass": 0.5, "clothes": 1.0},
                   "through": {**_FURNITURE, "bed": 0.0, "grass": 0.0, "clothes": 1.0}}, ("bed", "grass")),
)


def _dense(P: np.ndarray) -> np.ndarray:
    return np.vstack([a + np.outer(np.linspace(0, 1, 100, endpoint=False), b - a)
                      for a, b in zip(P[:-1], P[1:])])


def scene_rows(scene: RenderedScene, out_dir: Path, width: int = 320, height: int = 240) -> dict:
    """Map one world from scripted poses, plan with each table, write a picture per table."""
    from quadrupedgpt.perception.camera import Camera
    from quadrupedgpt.perception.oracle import OracleSegmenter
    from quadrupedgpt.world.poses import scripted_poses
    from quadrupedgpt.world.scenarios import make_world

    world = make_world(scene.world)
    model = world.build()
    x, y, yaw = world.spec.markers["start"]
    start = Pose2D(x, y, yaw)
    mapper, seg, times = Mapper.at_start(start), OracleSegmenter(), []
    with Camera(model, world.label_table(model), width=width, height=height) as cam:
        for T in scripted_poses(world, spacing_m=2.0, n_yaw=6, height_m=0.5, pitch_down_deg=20):
            frame = cam.render(cam_to_world=T)
            dets = [Detection(name, mask, frame.labels[uid][2])
                    for name, per_uid in seg.segment_instances(frame, scene.names).items()
                    for uid, mask in per_uid.items()]
            t = time.perf_counter()
            mapper.update(frame, dets)
            times.append(time.perf_counter() - t)
    nav = Navigator(mapper.map, mapper.memory)
    nav.set_goal(scene.goal)
    out: dict = {"frames": len(times), "update_ms_median": 1e3 * float(np.median(times))}
    for name, table in scene.tables.items():
        step = nav.step(start, table)
        out[f"{name}: status"] = step.status.value
        if step.plan is None:
            continue
        out[f"{name}: path length m"] = step.plan.length_m
        dense = _dense(step.plan.path_xy)
        for cat in scene.report:
            [fp] = world.footprints(cat).values()
            out[f"{name}: share of the path on {cat}"] = float(fp.contains(dense).mean())
        listed = ", ".join(f"{k} {v:g}" for k, v in table.items() if k not in _FURNITURE)
        save_map_figure(out_dir / f"planning_{scene.world}_{name}.png", mapper.map, step.cost_map.cost,
                        step.plan.path_rc, title=f"{scene.world} (rendered), '{name}': {listed}")
    return out
