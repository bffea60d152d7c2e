"""What the elevation map costs and how good it is, per camera resolution and map cell.

For each image size, one expert-preset episode (the controller on the terrain's heights and the
simulator's state, so every configuration sees the same walk) records the depth frames (every
``frame_every`` control steps), the true base poses, joint angles and feet. The frames are then fused into maps of each cell size, timing
each update (re-centre, back-project, self-filter, fuse) and the nearest-cell fill that the first
query after an update pays, and scoring the map after each frame (:func:`map_quality`). Run it on one
core:

    taskset -c 0 python -m quadrupedgpt.bench.elevation_cost --terrains upward_stairs,uneven_ground
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from quadrupedgpt.estimation.elevation import ElevationMapConfig
from quadrupedgpt.estimation.elevation_mapper import ElevationMapper, ElevationMapperConfig
from quadrupedgpt.estimation.elevation_metrics import map_quality
from quadrupedgpt.estimation.senses import SensingConfig
from quadrupedgpt.locomotion.episode import EpisodeConfig, make_sim, run_episode
from quadrupedgpt.locomotion.presets import resolve_params
from quadrupedgpt.robot.depth_camera import DepthCamera, DepthCameraConfig
from quadrupedgpt.terrain import get_terrain


def base_pose(sim) -> np.ndarray:
    """(4, 4) base-to-world at ``qpos`` (the simulator's truth: this benchmark measures cost)."""
    T = np.eye(4)
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, sim.data.qpos[3:7])
    T[:3, :3], T[:3, 3] = R.reshape(3, 3), sim.data.qpos[0:3]
    return T


def record(terrain_name: str, camera: DepthCameraConfig, seed: int = 0, frame_every: int = 3) -> dict:
    """Frames of one walk: depth, base pose, q, feet, contacts, time; and the render times (ms)."""
    out: dict = {"frames": [], "render_ms": [], "k": 0}

    def on_step(sim) -> None:
        if "cam" not in out:
            out["cam"] = DepthCamera(sim.model, camera, seed=seed)
        state = sim.state()
        if out["k"] % frame_every == 0:
            t0 = time.perf_counter()
            depth = out["cam"].render(sim.data)
            out["render_ms"].append((time.perf_counter() - t0) * 1e3)
            out["frames"].append((depth, base_pose(sim), state.q.copy(), state.foot_pos.copy(),
                                  state.foot_contact.copy(), state.foot_vel.copy(), sim.time_s))
        out["k"] += 1

    truth = EpisodeConfig(sensing=SensingConfig(ground="truth", state="truth"))
    run_episode(terrain_name, resolve_params("expert", terrain_name), seed=seed, config=truth, on_control_step=on_step)
    out.pop("cam").close()
    return out


def replay(rec: dict, terrain_name: str, camera: DepthCameraConfig, cell_m: float, seed: int = 0) -> dict:
    """Fuse the recorded frames into a map of ``cell_m`` cells: median costs (ms) and mean quality."""
    truth = get_terrain(terrain_name, seed=seed).height_at
    mapper = ElevationMapper(ElevationMapperConfig(map=ElevationMapConfig(cell_m=cell_m), camera=camera))
    fuse, fill, scores = [], [], []
    for i, (depth, T, q, feet, contact, vel, t) in enumerate(rec["frames"]):
        if i == 0:
            mapper.start(feet, T, t)
        mapper.add_feet(feet, contact, t, vel)
        t0 = time.perf_counter()
        mapper.add_depth(depth, T, t, q=q)
        t1 = time.perf_counter()
        mapper.map.filled()
        t2 = time.perf_counter()
        fuse.append((t1 - t0) * 1e3)
        fill.append((t2 - t1) * 1e3)
        scores.append(map_quality(mapper.map, truth, T[:2, 3], feet[:, :2]).as_dict())
    late = scores[len(scores) // 5:]          # after the first second: the steady state
    return {"fuse_ms": float(np.median(fuse)), "fill_ms": float(np.median(fill)),
            "render_ms": float(np.median(rec["render_ms"])),
            **{k: float(np.nanmean([s[k] for s in late])) for k in scores[0]}}


def mj_step_rate(terrain_name: str = "upward_stairs", steps: int = 2000) -> float:
    """Raw ``mj_step`` per second of the Go2 on the terrain (the machine's speed, as in MEASURED)."""
    sim = make_sim(get_terrain(terrain_name), 0, resolve_params("expert", terrain_name))
    t0 = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(sim.model, sim.data)
    return steps / (time.perf_counter() - t0)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--terrains", default="upward_stairs,uneven_ground")
    p.add_argument("--sizes", default="64x48,106x80,160x120")
    p.add_argument("--cells", default="0.02,0.03,0.04")
    args = p.parse_args(argv)
    print(f"raw mj_step on the stairs: {mj_step_rate():.0f} steps/s (an idle core of this machine: ~16,500)")
    print("| terrain | image | cell m | fuse ms | fill ms | render ms | RMSE m | p95 m | observed | feet observed |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name in args.terrains.split(","):
        for size in args.sizes.split(","):
            w, h = (int(v) for v in size.split("x"))
            camera = DepthCameraConfig(width=w, height=h)
            rec = record(name, camera)
            for cell in (float(c) for c in args.cells.split(",")):
                if abs(4.0 / cell - round(4.0 / cell)) > 1e-6:
                    cell = 4.0 / round(4.0 / cell)           # a whole number of cells on 4 m
                r = replay(rec, name, camera, cell)
                print(f"| {name} | {size} | {cell:.4f} | {r['fuse_ms']:.2f} | {r['fill_ms']:.2f} | "
                      f"{r['render_ms']:.1f} | {r['rmse_m']:.4f} | {r['p95_abs_m']:.4f} | "
                      f"{r['observed_share']:.2f} | {r['feet_observed_share']:.2f} |", flush=True)


if __name__ == "__main__":
    main()
