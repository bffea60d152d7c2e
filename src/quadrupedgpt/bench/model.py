"""``quadrupedgpt bench model``: why the project's Go2 model deviates from the official one where it does.

Each deviation of ``robot/assets/go2.xml`` from mujoco_menagerie's Go2 (the foot contact's solimp, the
joint damping, the 2.5 ms timestep) is undone on its own (:mod:`quadrupedgpt.robot.variants`), and the
official model itself runs where ``MENAGERIE_ROOT`` is set. Every model walks the same episodes: the
expert presets, ``--seeds`` seeds of each terrain, on the terrain's own heights and the simulator's state
(the physics and the controller alone; perception has its own benchmarks). Also measured: how deep the
feet sink into flat ground standing still (the foot sphere's centre below its radius). Writes
``model_parity.md`` and ``.json`` to ``--out-dir``.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
from pathlib import Path

import numpy as np

from quadrupedgpt.bench.locomotion import evaluate
from quadrupedgpt.estimation.senses import SensingConfig
from quadrupedgpt.locomotion.episode import EpisodeConfig
from quadrupedgpt.robot.go2 import FOOT_RADIUS_M, standing_pose
from quadrupedgpt.robot.placement import STAND_HEIGHT_M, place_standing
from quadrupedgpt.robot.sim import SimGo2, build_model
from quadrupedgpt.robot.variants import VARIANTS

TERRAINS = ("flat", "upward_stairs", "downward_stairs", "uneven_ground")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seeds", type=int, default=3, help="episodes per terrain and model (default 3)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--out-dir", default="benchmarks")


def models() -> list[str]:
    names = ["own", *(f"own:{v}" for v in VARIANTS)]
    return [*names, "menagerie"] if os.environ.get("MENAGERIE_ROOT") else names


def standing_sinkage_mm(model_name: str) -> float:
    """Mean depth (mm) of the foot spheres' lowest points below flat ground after 1 s standing still."""
    sim = SimGo2(build_model(source=model_name, depth_camera=None))
    place_standing(sim, 0.0, 0.0)
    q = standing_pose(STAND_HEIGHT_M)
    for _ in range(200):
        s = sim.state()
        sim.apply_torques(60.0 * (q - s.q) - 2.0 * s.dq + s.joint_bias)
        sim.step()
    return float(-(sim.state().foot_pos[:, 2] - FOOT_RADIUS_M).mean() * 1000)


def run(args: argparse.Namespace) -> int:
    truth = SensingConfig(ground="truth", state="truth")
    rows = {}
    for name in models():
        table = evaluate(list(TERRAINS), "expert", args.seeds, args.workers,
                         episode=EpisodeConfig(sensing=truth, model=name))
        rows[name] = {"sinkage_mm": standing_sinkage_mm(name),
                      "terrains": {t: {"r_vxy": v["r_vxy"], "falls": v["falls"], "episodes": v["episodes"]}
                                   for t, v in table.items()}}
    command = "quadrupedgpt bench model " + " ".join(shlex.quote(a) for a in sys.argv[3:])
    lines = ["# The project's Go2 model against the official one", "", f"Command: `{command.strip()}`", "",
             "Expert presets on the terrains' own heights and the simulator's state (the physics and the "
             "controller alone); r_vxy (falls / episodes). Sinkage: the feet's depth below flat ground "
             "standing still.", "",
             "| model | sinkage (mm) | " + " | ".join(TERRAINS) + " | mean r_vxy |",
             "|---|---|" + "---|" * (len(TERRAINS) + 1)]
    for name, row in rows.items():
        cells = [f"{row['terrains'][t]['r_vxy']:.1f} ({row['terrains'][t]['falls']}/{row['terrains'][t]['episodes']})"
                 for t in TERRAINS]
        mean = np.mean([row["terrains"][t]["r_vxy"] for t in TERRAINS])
        lines.append(f"| {name} | {row['sinkage_mm']:.1f} | " + " | ".join(cells) + f" | {mean:.1f} |")
    text = "\n".join(lines) + "\n"
    print(text)
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "model_parity.md").write_text(text)
    (out / "model_parity.json").write_text(json.dumps(rows, indent=1))
    return 0
