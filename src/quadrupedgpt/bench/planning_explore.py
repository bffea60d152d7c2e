"""Exploration in the loop on rendered worlds, part of ``bench planning``: a kinematic robot (it moves
``step_m`` along the plan per frame and faces its motion) with the Go2 head camera (0.34 m, 15 degrees
down, 160 x 120), oracle detections, the mapper and the navigator, until the goal is reached. The
travelled distance is compared with the plan from the start on the final map (the route a robot
that knew the room would take)."""

from __future__ import annotations

import math

import numpy as np

from quadrupedgpt.mapping.detections import Detection
from quadrupedgpt.mapping.geometry import Pose2D
from quadrupedgpt.mapping.mapper import Mapper
from quadrupedgpt.planning.navigator import NavGoal, Navigator, NavStatus

TASKS = (
    ("frontier_wall", NavGoal("ball", {"colour": "red"}), ("ball", "chair", "sofa", "table", "wall"),
     {"chair": 1.0, "sofa": 1.0, "table": 1.0, "wall": 1.0, "ball": 1.0}),
    ("bed_grass_clothes", NavGoal("clothes", {"colour": "blue"}),
     ("bed", "grass", "clothes", "sofa", "table", "chair", "plant", "cabinet", "wall"),
     {"bed": 0.0, "grass": 0.0, "clothes": 1.0, "sofa": 1.0, "table": 1.0, "chair": 1.0, "plant": 1.0,
      "cabinet": 1.0, "wall": 1.0}),
)


def explore_rows(max_steps: int = 80, step_m: float = 0.6) -> dict[str, dict]:
    """One run per task; numbers by world name."""
    from quadrupedgpt.perception.camera import Camera
    from quadrupedgpt.perception.camera_pose import pose_from_yaw_pitch
    from quadrupedgpt.perception.oracle import OracleSegmenter
    from quadrupedgpt.world.scenarios import make_world

    out: dict[str, dict] = {}
    for world_name, goal, names, costs in TASKS:
        world = make_world(world_name)
        model = world.build()
        x, y, yaw = world.spec.markers["start"]
        start = pose = Pose2D(x, y, yaw)
        mapper, seg = Mapper.at_start(start), OracleSegmenter()
        nav = Navigator(mapper.map, mapper.memory)
        nav.set_goal(goal)
        travelled, first_seen, step = 0.0, None, None
        with Camera(model, world.label_table(model), width=160, height=120) as cam:
            for k in range(max_steps):
                frame = cam.render(cam_to_world=pose_from_yaw_pitch((pose.x, pose.y, 0.34), pose.yaw,
                                                                    math.radians(15)))
                mapper.update(frame, [Detection(n, mask, frame.labels[uid][2])
                                      for n, per_uid in seg.segment_instances(frame, names).items()
                                      for uid, mask in per_uid.items()], robot_pose=pose)
                step = nav.step(pose, costs)
                if step.status is NavStatus.TO_GOAL and first_seen is None:
                    first_seen = k
                if step.status not in (NavStatus.TO_GOAL, NavStatus.EXPLORING):
                    break
                nxt = step.plan.lookahead(pose.xy, step_m)
                d = nxt - pose.xy
                travelled += float(np.hypot(*d))
                pose = Pose2D(nxt[0], nxt[1], math.atan2(d[1], d[0]) if np.hypot(*d) > 1e-9 else pose.yaw)
        known = Navigator(mapper.map, mapper.memory)
        known.set_goal(goal)
        best = known.step(start, costs)
        out[world_name] = {"goal": f"{' '.join(goal.attributes.values())} {goal.category}".strip(),
                           "status": step.status.value, "frames": k + 1,
                           "frame goal first in memory": first_seen, "travelled m": travelled,
                           "known-map path m": best.plan.length_m if best.plan else None}
    return out


def explore_markdown(explored: dict[str, dict]) -> str:
    """The exploration rows as a Markdown section."""
    lines = ["", "## Exploration in the loop (rendered worlds, kinematic robot, 0.6 m per frame)", "",
             ("| world | goal | status | frames | goal first in memory at frame | travelled m "
              "| known-map path m |"),
             "|---|---|---|---:|---:|---:|---:|"]
    for world, r in explored.items():
        if "status" not in r:
            lines.append(f"| {world} | skipped: {r.get('reason', '')} | | | | | |")
            continue
        known = f"{r['known-map path m']:.2f}" if r["known-map path m"] is not None else "-"
        lines.append(f"| {world} | {r['goal']} | {r['status']} | {r['frames']} "
                     f"| {r['frame goal first in memory']} | {r['travelled m']:.2f} | {known} |")
    return "\n".join(lines) + "\n"
