"""How good an elevation map is against the true ground: for judges and benchmarks, never the robot.

:func:`map_quality` compares each observed cell's height with the true height at the cell's centre
(``true_height(x, y)``, e.g. ``terrain.height_at``) over the cells whose centres lie within ``radius_m``
of the robot; it also gives the share of those cells observed, and the share of the cells within
``foot_radius_m`` of each foot that are observed (where the controller puts its feet).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from quadrupedgpt.estimation.elevation import ElevationMap


@dataclass(frozen=True)
class MapQuality:
    """``rmse_m``, ``p95_abs_m``: height error of the observed cells near the robot (NaN: none);
    ``bad_share``: share of them off by more than ``bad_m``; ``observed_share``: observed share of
    the cells near the robot; ``feet_observed_share``: observed share of the cells around the feet."""

    rmse_m: float
    p95_abs_m: float
    bad_share: float
    observed_share: float
    feet_observed_share: float

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def map_quality(emap: ElevationMap, true_height: Callable[[np.ndarray, np.ndarray], np.ndarray],
                robot_xy: np.ndarray, feet_xy: np.ndarray | None = None, radius_m: float = 1.5,
                foot_radius_m: float = 0.05, bad_m: float = 0.05) -> MapQuality:
    """The map against ``true_height`` around ``robot_xy`` (2,) and the feet ``feet_xy`` (F, 2)."""
    xs, ys = emap.cell_centers()
    X, Y = np.meshgrid(xs, ys)
    near = np.hypot(X - robot_xy[0], Y - robot_xy[1]) <= radius_m
    seen = near & emap.observed
    if seen.any():
        err = emap.height[seen] - np.asarray(true_height(X[seen], Y[seen]), dtype=float)
        rmse = float(np.sqrt(np.mean(err ** 2)))
        p95 = float(np.percentile(np.abs(err), 95))
        bad = float(np.mean(np.abs(err) > bad_m))
    else:
        rmse = p95 = bad = float("nan")
    observed_share = float(seen.sum() / max(near.sum(), 1))
    feet_share = float("nan")
    if feet_xy is not None and len(feet_xy):
        f = np.asarray(feet_xy, dtype=float).reshape(-1, 2)
        around = np.zeros_like(near)
        for fx, fy in f:
            around |= np.hypot(X - fx, Y - fy) <= foot_radius_m
        feet_share = float((around & emap.observed).sum() / max(around.sum(), 1))
    return MapQuality(rmse, p95, bad, observed_share, feet_share)
