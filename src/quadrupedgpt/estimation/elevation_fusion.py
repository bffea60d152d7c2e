"""The per-cell fusion of height measurements (after Fankhauser et al., elevation_mapping), vectorised.

The functions work on flat (1-D) views of the map's arrays and flat cell indices, so that N maps stacked
as ``(N, rows, cols)`` fuse with the same code (cell index ``n * rows * cols + r * cols + c``).

1. :func:`top_surface_per_cell`: of one frame's points in a cell, the surface is the top: the points
   within ``band_m`` of the highest (a point much lower than another one in the same cell saw past
   an edge or through a gap). Their mean height and mean variance are the cell's measurement. The
   highest point alone (elevation_mapping's rule) sits half a cell's rise above the cell's centre on
   a slope: +5 mm on the 0.4 slope with 4 cm cells, and the controller, given the true heights
   raised 5 mm, fell in 2 of 10 downhill episodes.
2. :func:`kalman_update`: a 1-D Kalman update of each cell's height ``h`` (variance ``P``) with the
   measurement ``z`` (variance ``R``). The prior variance first grows with the time since the cell's
   last update, ``P <- P + q (t - t_cell)`` (process noise: old cells yield to new evidence). Then
   ``K = P / (P + R)``, ``h <- h + K (z - h)``, ``P <- (1 - K) P = P R / (P + R)``, except where the cell
   was never observed or the Mahalanobis distance ``|z - h| / sqrt(P + R)`` exceeds ``gate_sigma``:
   there the measurement replaces the estimate (``h <- z``, ``P <- R``): the world changed or the old
   value was wrong (a point seen past an edge, a moved object).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def top_surface_per_cell(cells: np.ndarray, z: np.ndarray, var: np.ndarray, n_cells: int,
                         band_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Of points with flat cell indices ``cells (P,)``, heights ``z (P,)`` and variances ``var (P,)``:
    the distinct cells hit (sorted), and in each the mean height and mean variance of the points
    within ``band_m`` of its highest point (``band_m = 0``: the highest point alone)."""
    top = np.full(n_cells, -np.inf)
    np.maximum.at(top, cells, z)
    hit = np.flatnonzero(top > -np.inf)
    keep = z >= top[cells] - band_m
    c = cells[keep]
    n = np.bincount(c, minlength=n_cells)[hit]
    z_mean = np.bincount(c, weights=z[keep], minlength=n_cells)[hit] / n
    var_mean = np.bincount(c, weights=var[keep], minlength=n_cells)[hit] / n
    return hit, z_mean, var_mean


@dataclass(frozen=True)
class FusionCounts:
    """What one update did: cells fused by the Kalman update, cells replaced (first observation or
    gated out), and points used."""

    points: int = 0
    fused: int = 0
    replaced: int = 0

    @property
    def cells(self) -> int:
        return self.fused + self.replaced


def kalman_update(height: np.ndarray, variance: np.ndarray, time_s: np.ndarray, cells: np.ndarray,
                  z: np.ndarray, var_z: np.ndarray, t_s: float, gate_sigma: float,
                  process_noise_m2_per_s: float) -> tuple[int, int]:
    """Fuse one measurement per cell, in place, into the flat arrays ``height`` (NaN: never observed),
    ``variance`` (m^2 at the cell's last update) and ``time_s`` (its time); returns (fused, replaced).
    ``cells`` must be distinct."""
    h = height[cells]
    dt = np.maximum(t_s - time_s[cells], 0.0)
    P = variance[cells] + process_noise_m2_per_s * np.where(np.isfinite(dt), dt, 0.0)
    with np.errstate(invalid="ignore"):
        S = P + var_z
        replace = ~np.isfinite(h) | ((z - h) ** 2 > gate_sigma ** 2 * S)
        K = np.where(replace, 1.0, P / S)
        height[cells] = np.where(replace, z, h + K * (z - h))
        variance[cells] = np.where(replace, var_z, P * var_z / S)
    time_s[cells] = t_s
    n_replaced = int(np.count_nonzero(replace))
    return len(cells) - n_replaced, n_replaced
