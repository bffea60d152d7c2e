"""Ground-plane estimate from the feet.

The latest touch-down points p_FL, p_FR, p_RL, p_RR define a plane z = a + b x + c y through their
centroid. Its slopes come from pair averages in the heading frame (front pair vs rear pair for the
slope along the heading, left pair vs right pair across it) rather than a least-squares fit, which a
diagonal trot would twist; each touch-down moves the slopes by a low-pass factor ``alpha``.
It gives the ground height under the body and the slope for body pitch/roll references on slopes and
stairs.
"""

from __future__ import annotations

import numpy as np

FRONT, REAR, LEFT, RIGHT = [0, 1], [2, 3], [0, 2], [1, 3]


class GroundPlane:
    def __init__(self, foot_points: np.ndarray, alpha: float = 0.5):
        self.points = np.array(foot_points, dtype=float).reshape(4, 3)
        self.alpha = alpha
        self.slope_fwd = 0.0   # dz/ds along the heading
        self.slope_left = 0.0  # dz/dl to the left
        self.yaw = 0.0
        self._fit(first=True)

    def touchdown(self, leg: int, point: np.ndarray, yaw: float = 0.0) -> None:
        self.points[leg] = point
        self.yaw = yaw
        self._fit()

    def _fit(self, first: bool = False) -> None:
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        fwd = self.points[:, 0] * c + self.points[:, 1] * s
        left = -self.points[:, 0] * s + self.points[:, 1] * c
        z = self.points[:, 2]
        k_fwd = _pair_slope(fwd, z, FRONT, REAR)
        k_left = _pair_slope(left, z, LEFT, RIGHT)
        a = 1.0 if first else self.alpha
        self.slope_fwd += a * (k_fwd - self.slope_fwd)
        self.slope_left += a * (k_left - self.slope_left)
        self.b = self.slope_fwd * c - self.slope_left * s
        self.c = self.slope_fwd * s + self.slope_left * c
        centroid = self.points.mean(axis=0)
        self.a = float(centroid[2] - self.b * centroid[0] - self.c * centroid[1])

    def height(self, x: float, y: float) -> float:
        return self.a + self.b * x + self.c * y

    surface = height

    def update(self, base_xy: np.ndarray, yaw: float) -> None:
        """The feet update the plane at touch-down; nothing to do per step."""

    def normal(self) -> np.ndarray:
        n = np.array([-self.b, -self.c, 1.0])
        return n / np.linalg.norm(n)

    def pitch_roll(self, yaw: float) -> tuple[float, float]:
        """Body pitch and roll (rad) that align the base with the plane (positive pitch = nose down)."""
        ds = self.b * np.cos(yaw) + self.c * np.sin(yaw)       # rise along the heading
        dl = -self.b * np.sin(yaw) + self.c * np.cos(yaw)      # rise to the left
        return float(-np.arctan(ds)), float(np.arctan(dl))


def _pair_slope(coord: np.ndarray, z: np.ndarray, first: list[int], second: list[int]) -> float:
    run = coord[first].mean() - coord[second].mean()
    if abs(run) < 0.05:
        return 0.0
    return float((z[first].mean() - z[second].mean()) / run)


class MapGround:
    """Ground from an elevation map ``height_fn(x, y) -> z`` (vectorised; in simulation the terrain
    itself, on a robot an elevation map from its depth camera), as legged_gym's height measurements.

    ``surface`` is the map (for footholds). ``height``/``pitch_roll``/``normal`` describe a plane fitted
    by least squares to the map on a 0.6 m x 0.3 m patch under the body, low-passed with ``alpha`` at
    each :meth:`update`, so that stair edges do not jerk the body references.
    """

    _S, _L = np.meshgrid(np.linspace(-0.3, 0.3, 5), np.linspace(-0.15, 0.15, 3))

    def __init__(self, height_fn, alpha: float = 0.3):
        self.height_fn = height_fn
        self.alpha = alpha
        self.slope_fwd = self.slope_left = 0.0
        self.a = self.b = self.c = 0.0
        self._first = True

    def surface(self, x, y):
        return self.height_fn(x, y)

    def touchdown(self, leg: int, point: np.ndarray, yaw: float = 0.0) -> None:
        """Feet carry no extra information here."""

    def update(self, base_xy: np.ndarray, yaw: float) -> None:
        c, s = np.cos(yaw), np.sin(yaw)
        xs = base_xy[0] + self._S * c - self._L * s
        ys = base_xy[1] + self._S * s + self._L * c
        z = np.asarray(self.height_fn(xs, ys), dtype=float).ravel()
        A = np.column_stack([np.ones(z.size), self._S.ravel(), self._L.ravel()])
        (z0, k_fwd, k_left), *_ = np.linalg.lstsq(A, z, rcond=None)
        a = 1.0 if self._first else self.alpha
        self._first = False
        self.slope_fwd += a * (k_fwd - self.slope_fwd)
        self.slope_left += a * (k_left - self.slope_left)
        self.b = self.slope_fwd * c - self.slope_left * s
        self.c = self.slope_fwd * s + self.slope_left * c
        self.a = float(z0 - self.b * base_xy[0] - self.c * base_xy[1])

    height = GroundPlane.height
    normal = GroundPlane.normal
    pitch_roll = GroundPlane.pitch_roll


def adapt_footholds(height_fn, footholds: np.ndarray, radius_m: float = 0.06, spacing_m: float = 0.03,
                    slope_weight: float = 1.0, distance_weight: float = 20.0) -> np.ndarray:
    """Move each nominal foothold (N, 2) to the least sloped nearby spot of the elevation map.

    Candidates lie on a grid of ``spacing_m`` within ``radius_m``; each scores
    slope_weight · |∇h| + distance_weight · |offset|², with ∇h from central differences of ±1 cm.
    """
    r = np.arange(-radius_m, radius_m + 1e-9, spacing_m)
    ox, oy = np.meshgrid(r, r)
    keep = ox ** 2 + oy ** 2 <= radius_m ** 2 + 1e-12
    off = np.column_stack([ox[keep], oy[keep]])                       # (K, 2)
    cand = footholds[:, None, :] + off[None, :, :]                    # (N, K, 2)
    e = 0.01
    cx, cy = cand[..., 0], cand[..., 1]
    gx = (height_fn(cx + e, cy) - height_fn(cx - e, cy)) / (2 * e)
    gy = (height_fn(cx, cy + e) - height_fn(cx, cy - e)) / (2 * e)
    score = slope_weight * np.hypot(gx, gy) + distance_weight * np.sum(off ** 2, axis=1)[None, :]
    best = np.argmin(score, axis=1)
    return cand[np.arange(len(footholds)), best]


def shin_clear_footholds(height_fn, footholds: np.ndarray, heading_rad: float, calf_cot: float = 1.4,
                         margin_m: float = 0.0, max_shift_m: float = 0.18, step_m: float = 0.02,
                         reach_m: float = 0.16, edge_gap_m: float = 0.04,
                         prefer: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Move footholds (N, 2) along the heading so that the calf clears the ground behind them.

    The Go2's calves slant back and up from the foot (about ``1/calf_cot`` run per unit rise), so a
    foot placed just past a step down or a crest rests its shin on the edge. A foothold is clear when,
    at every distance b behind it up to ``reach_m``, the ground is below z_foot + max(calf_cot · b − margin,
    1 cm),
    and the ground ``edge_gap_m`` ahead and behind is within 3 cm of its height (not on an edge, not
    against a riser). The smallest
    forward or backward shift (steps of ``step_m``, up to ``max_shift_m``) that is clear is taken, or
    the smallest in the direction ``prefer[i]`` (+1 forward, −1 back, 0 either) where one is clear; a
    foothold that no shift clears stays where it was. Returns the footholds and the signs of the shifts.
    """
    d = np.array([np.cos(heading_rad), np.sin(heading_rad)])
    shifts = np.arange(step_m, max_shift_m + 1e-9, step_m)
    shifts = np.concatenate([[0.0], np.ravel(np.column_stack([shifts, -shifts]))])   # 0, +s, -s, ...
    behind = np.arange(0.02, reach_m + 1e-9, 0.02)
    cand = footholds[:, None, :] + shifts[None, :, None] * d                          # (N, S, 2)
    z = np.asarray(height_fn(cand[..., 0], cand[..., 1]), dtype=float)                 # (N, S)
    pts = cand[..., None, :] - behind[None, None, :, None] * d                         # (N, S, B, 2)
    zb = np.asarray(height_fn(pts[..., 0], pts[..., 1]), dtype=float)                  # (N, S, B)
    shin_ok = np.all(zb - z[..., None] <= np.maximum(calf_cot * behind - margin_m, 0.01), axis=-1)
    ahead = cand + edge_gap_m * d
    back = cand - edge_gap_m * d
    za = np.asarray(height_fn(ahead[..., 0], ahead[..., 1]), dtype=float)
    zk = np.asarray(height_fn(back[..., 0], back[..., 1]), dtype=float)
    flat = 0.03
    ok = shin_ok & (np.abs(za - z) <= flat) & (zk >= z - flat)     # not on or against an edge
    sign = np.sign(shifts)
    if prefer is not None:
        pref = np.asarray(prefer)[:, None]
        same = ok & ((pref == 0) | (sign[None, :] == 0) | (sign[None, :] == pref))
        ok = np.where(same.any(axis=1, keepdims=True), same, ok)
    first = np.argmax(ok, axis=1)                                                     # 0 if none
    first[~ok.any(axis=1)] = 0
    return cand[np.arange(len(footholds)), first], sign[first]


def map_normals(height_fn, xy: np.ndarray, half_span_m: float) -> np.ndarray:
    """Unit normals (..., 3) of the elevation map at points ``xy`` (..., 2) (one vectorised call of
    ``height_fn``).

    Along each axis the slope is the one-sided difference over ``half_span_m`` (ahead or behind) of the
    smaller magnitude, or zero where the two differ in sign (minmod): on a smooth slope that is its
    slope, next to a step edge the tread's (a foot there stands on the tread, not on the riser), on a
    crest or in a crease zero."""
    e = half_span_m
    offsets = np.array([[0.0, 0.0], [e, 0.0], [-e, 0.0], [0.0, e], [0.0, -e]])
    pts = xy[None] + offsets.reshape((5,) + (1,) * (xy.ndim - 1) + (2,))
    z = np.asarray(height_fn(pts[..., 0], pts[..., 1]), dtype=float)

    def minmod(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.where(a * b > 0, np.sign(a) * np.minimum(np.abs(a), np.abs(b)), 0.0)

    gx = minmod(z[1] - z[0], z[0] - z[2]) / e
    gy = minmod(z[3] - z[0], z[0] - z[4]) / e
    n = np.stack([-gx, -gy, np.ones_like(gx)], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)
