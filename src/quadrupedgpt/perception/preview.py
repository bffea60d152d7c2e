"""Look at what the camera renders: one PNG per frame with RGB | depth | segmentation side by side.

    python -m quadrupedgpt.perception.preview --world bed_grass_clothes --out out/preview

writes the head-camera view from the world's ``start`` marker and a view from above.
Depth is coloured with matplotlib's ``turbo`` over [0, ``max_depth_m``] (black: no return);
segmentation gives each instance uid a fixed colour (black: background).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from quadrupedgpt.perception.frame import RGBDFrame

_PALETTE = np.random.default_rng(7).integers(40, 256, size=(4096, 3)).astype(np.uint8)
_PALETTE[0] = 0


def depth_image(depth: np.ndarray, max_depth_m: float = 8.0) -> np.ndarray:
    """(H, W, 3) uint8 turbo colouring of metric depth; 0 / NaN (no return) is black."""
    from matplotlib import colormaps

    d = np.nan_to_num(np.asarray(depth, float), nan=0.0)
    rgb = (colormaps["turbo"](np.clip(d / max_depth_m, 0.0, 1.0))[..., :3] * 255).astype(np.uint8)
    rgb[d <= 0] = 0
    return rgb


def seg_image(seg_ids: np.ndarray | None, shape: tuple[int, int]) -> np.ndarray:
    """(H, W, 3) uint8: a fixed colour per instance uid (all black without segmentation)."""
    if seg_ids is None:
        return np.zeros((*shape, 3), np.uint8)
    return _PALETTE[np.asarray(seg_ids) % len(_PALETTE)]


def frame_panel(frame: RGBDFrame, max_depth_m: float = 8.0) -> np.ndarray:
    """RGB, depth and segmentation of one frame side by side: (H, 3 W, 3) uint8."""
    h, w = frame.rgb.shape[:2]
    return np.concatenate([frame.rgb, depth_image(frame.depth, max_depth_m),
                           seg_image(frame.seg_ids, (h, w))], axis=1)


def main(argv: list[str] | None = None) -> int:
    import imageio.v3 as iio

    from quadrupedgpt.perception.camera import Camera
    from quadrupedgpt.perception.camera_pose import look_at, pose_from_yaw_pitch
    from quadrupedgpt.world.scenarios import WORLDS, make_world

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--world", default="bed_grass_clothes", choices=sorted(WORLDS))
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=Path("out/preview"))
    p.add_argument("--width", type=int, default=320)
    p.add_argument("--height", type=int, default=240)
    args = p.parse_args(argv)
    world = make_world(args.world, args.seed)
    model = world.build()
    lo, hi = world.bounds
    x, y, yaw = world.spec.markers.get("start", ((lo[0] + 0.5), (lo[1] + hi[1]) / 2, 0.0))
    views = {"head": pose_from_yaw_pitch((x, y, 0.34), yaw, np.deg2rad(15.0)),
             "above": look_at((lo[0] + 0.3, lo[1] + 0.3, 0.6 * float(np.max(hi - lo))), ((lo + hi) / 2).tolist() + [0.0])}
    args.out.mkdir(parents=True, exist_ok=True)
    with Camera(model, world.label_table(model), width=args.width, height=args.height) as cam:
        for name, pose in views.items():
            path = args.out / f"{world.name}_{name}.png"
            iio.imwrite(path, frame_panel(cam.render(cam_to_world=pose)))
            print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
