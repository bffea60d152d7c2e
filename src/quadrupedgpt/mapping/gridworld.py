"""A 2.5D grid world with an exact ray-cast depth camera, for testing and benchmarking the mapper.

The world is a height field on square cells: each cell holds a prism from the floor (z = 0) up to
``heights[r, c]`` and an instance id (0 = unlabelled: plain floor, or a wall). Terrain patches are
labelled cells of height 0. A pinhole camera ray ``p(t) = o + t d`` with ``d = R (x_n, y_n, 1)`` has
``t`` equal to the optical depth. Rays walk the grid cell by cell (Amanatides-Woo traversal, all
pixels at once); a ray hits the prism of the cell it is in when its height drops to the prism's top
inside the cell, or when it enters the cell below that top. Rays leaving the grid give no return.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.perception.frame import CameraIntrinsics, RGBDFrame


def look_pose(x: float, y: float, yaw: float, height_m: float = 0.4,
              pitch_down_rad: float = 0.25) -> np.ndarray:
    """cam_to_world (4, 4) of a camera at (x, y, height) looking along ``yaw``, tilted down by the pitch;
    optical frame x right, y down, z forward."""
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch_down_rad), math.sin(pitch_down_rad)
    z = np.array([cy * cp, sy * cp, -sp])
    xr = np.array([sy, -cy, 0.0])
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = xr, np.cross(z, xr), z, (x, y, height_m)
    return T


@dataclass
class GridWorld:
    """Cells of ``cell_size_m``; cell (r, c) spans x in origin_x + [c, c+1) s, y in origin_y + [r, r+1) s."""

    rows: int
    cols: int
    cell_size_m: float = 0.05
    origin_xy: tuple[float, float] = (0.0, 0.0)
    heights: np.ndarray = field(init=False)
    ids: np.ndarray = field(init=False)
    categories: dict[int, str] = field(default_factory=dict)
    attributes: dict[int, dict[str, str]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.heights = np.zeros((self.rows, self.cols))
        self.ids = np.zeros((self.rows, self.cols), np.int32)

    def _slices(self, x0: float, y0: float, x1: float, y1: float) -> tuple[slice, slice]:
        s, (ox, oy) = self.cell_size_m, self.origin_xy
        c0, c1 = (int(round((v - ox) / s)) for v in (x0, x1))
        r0, r1 = (int(round((v - oy) / s)) for v in (y0, y1))
        return slice(max(r0, 0), min(r1, self.rows)), slice(max(c0, 0), min(c1, self.cols))

    def add_wall(self, x0: float, y0: float, x1: float, y1: float, height_m: float = 2.0) -> None:
        """An unlabelled prism (a geometric obstacle only) over the rectangle, in world m."""
        sl = self._slices(x0, y0, x1, y1)
        self.heights[sl], self.ids[sl] = height_m, 0

    def add(self, category: str, x0: float, y0: float, x1: float, y1: float, height_m: float = 0.0,
            **attributes: str) -> int:
        """A labelled object (height > 0) or terrain patch (height 0); returns its instance id."""
        iid = max(self.categories, default=0) + 1
        sl = self._slices(x0, y0, x1, y1)
        self.heights[sl], self.ids[sl] = height_m, iid
        self.categories[iid], self.attributes[iid] = category, dict(attributes)
        return iid

    def footprint(self, iid: int) -> np.ndarray:
        """(rows, cols) bool cells of one instance."""
        return self.ids == iid

    def raycast(self, intr: CameraIntrinsics, cam_to_world: np.ndarray,
                max_depth_m: float = 6.0) -> tuple[np.ndarray, np.ndarray]:
        """Depth (H, W) float32 in m (NaN = no return) and hit instance ids (H, W) (-1 = no return)."""
        H, W = intr.height, intr.width
        v, u = np.mgrid[0:H, 0:W]
        rays = np.stack([(u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy, np.ones_like(u, float)], -1)
        T = np.asarray(cam_to_world, float)
        d = rays.reshape(-1, 3) @ T[:3, :3].T
        o = T[:3, 3]
        s = self.cell_size_m
        gx, gy = (o[0] - self.origin_xy[0]) / s, (o[1] - self.origin_xy[1]) / s
        n = d.shape[0]
        ix, iy = np.full(n, math.floor(gx)), np.full(n, math.floor(gy))
        with np.errstate(divide="ignore", invalid="ignore"):
            stx, sty = np.where(d[:, 0] > 0, 1, -1), np.where(d[:, 1] > 0, 1, -1)
            tdx, tdy = np.abs(s / d[:, 0]), np.abs(s / d[:, 1])
            tmx = np.where(d[:, 0] != 0, ((ix + (stx > 0)) - gx) * s / d[:, 0], np.inf)
            tmy = np.where(d[:, 1] != 0, ((iy + (sty > 0)) - gy) * s / d[:, 1], np.inf)
        depth, hit_id = np.full(n, np.nan), np.full(n, -1, np.int64)
        t_in = np.zeros(n)
        active = np.arange(n)
        while active.size:
            a = active
            inside = (ix[a] >= 0) & (ix[a] < self.cols) & (iy[a] >= 0) & (iy[a] < self.rows)
            a = a[inside]
            h = self.heights[iy[a], ix[a]]
            t_out = np.minimum(tmx[a], tmy[a])
            z_in, z_out = o[2] + t_in[a] * d[a, 2], o[2] + t_out * d[a, 2]
            side = z_in <= h
            with np.errstate(divide="ignore", invalid="ignore"):
                top = ~side & (z_out <= h) & (d[a, 2] < 0)
                t_hit = np.where(side, t_in[a], (h - o[2]) / d[a, 2])
            hit = (side | top) & (t_hit <= max_depth_m)
            hi = a[hit]
            depth[hi], hit_id[hi] = t_hit[hit], self.ids[iy[hi], ix[hi]]
            go = a[~(side | top) & (t_in[a] <= max_depth_m)]
            xs = tmx[go] < tmy[go]
            gx_, gy_ = go[xs], go[~xs]
            t_in[gx_], ix[gx_], tmx[gx_] = tmx[gx_], ix[gx_] + stx[gx_], tmx[gx_] + tdx[gx_]
            t_in[gy_], iy[gy_], tmy[gy_] = tmy[gy_], iy[gy_] + sty[gy_], tmy[gy_] + tdy[gy_]
            active = go
        return depth.reshape(H, W).astype(np.float32), hit_id.reshape(H, W)

    def render(self, intr: CameraIntrinsics, cam_to_world: np.ndarray, time_s: float = 0.0,
               max_depth_m: float = 6.0) -> RGBDFrame:
        """An RGBDFrame with depth, a flat colour per instance, and sim labels (seg ids = instance ids)."""
        depth, ids = self.raycast(intr, cam_to_world, max_depth_m)
        rng = np.random.default_rng(7)
        palette = rng.integers(40, 255, size=(max(self.categories, default=0) + 2, 3)).astype(np.uint8)
        palette[0] = (200, 200, 200)
        rgb = palette[np.clip(ids, 0, None)]
        labels = {i: (c, i, self.attributes.get(i, {})) for i, c in self.categories.items()}
        T = np.asarray(cam_to_world, float)
        return RGBDFrame(rgb, depth, intr, T, time_s, ids.astype(np.int32), labels)

    def masks(self, frame: RGBDFrame) -> tuple[dict[str, np.ndarray], dict[str, dict[str, str]]]:
        """Oracle masks per category from the frame's seg ids, and each category's attributes."""
        out: dict[str, np.ndarray] = {}
        attrs: dict[str, dict[str, str]] = {}
        for iid, cat in self.categories.items():
            m = frame.seg_ids == iid
            if m.any():
                out[cat] = out[cat] | m if cat in out else m
                attrs.setdefault(cat, dict(self.attributes.get(iid, {})))
        return out, attrs
