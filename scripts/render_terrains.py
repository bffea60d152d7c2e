"""Render the six registered terrains, with the Go2 at its start for scale, into one PNG grid.

Usage: python scripts/render_terrains.py [--out docs/img/terrains.png] [--width 480 --height 360]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import mujoco
import numpy as np

import quadrupedgpt
from quadrupedgpt.render import Renderer, TrackingCamera
from quadrupedgpt.terrain import TERRAIN_NAMES, Terrain, get_terrain

GO2_XML = Path(quadrupedgpt.__file__).parent / "robot" / "assets" / "go2.xml"


def render_terrain(terrain: Terrain, width: int, height: int) -> np.ndarray:
    """One RGB image of ``terrain`` with the Go2 standing (home pose) on the start platform."""
    spec = mujoco.MjSpec.from_file(str(GO2_XML))
    terrain.add_to_spec(spec)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    data.qpos[2] += terrain.start_height + 0.01
    mujoco.mj_forward(model, data)
    lookat = (1.2, 0.0, terrain.start_height * 0.6)
    camera = TrackingCamera(body=None, lookat=lookat, distance_m=6.5, azimuth_deg=35.0, elevation_deg=-28.0)
    with Renderer(model, data, width, height, camera) as renderer:
        return renderer.frame()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs/img/terrains.png")
    parser.add_argument("--width", type=int, default=480)
    parser.add_argument("--height", type=int, default=360)
    args = parser.parse_args()
    fig, axes = plt.subplots(2, 3, figsize=(3 * args.width / 100, 2 * args.height / 100 + 0.6), dpi=100)
    for ax, name in zip(axes.ravel(), TERRAIN_NAMES):
        terrain = get_terrain(name)
        ax.imshow(render_terrain(terrain, args.width, args.height))
        ax.set_title(f"{name}  (start z = {terrain.start_height:+.2f} m)", fontsize=11)
        ax.axis("off")
    fig.tight_layout()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
