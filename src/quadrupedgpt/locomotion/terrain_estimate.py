"""Ground-plane estimate from the feet: a least-squares plane z = a + b x + c y through the latest
touch-down points of the four feet. Gives the ground height under the body and its slope along the
heading (for body pitch and height references on slopes and stairs)."""

from __future__ import annotations

import numpy as np


class GroundPlane:
    def __init__(self, foot_points: np.ndarray):
        self.points = np.array(foot_points, dtype=float).reshape(4, 3)
        self._fit()

    def touchdown(self, leg: int, point: np.ndarray, yaw: float = 0.0) -> None:
        self.points[leg] = point
        self._fit()

    def _fit(self) -> None:
        A = np.column_stack([np.ones(4), self.points[:, 0], self.points[:, 1]])
        coef, *_ = np.linalg.lstsq(A, self.points[:, 2], rcond=None)
        self.a, self.b, self.c = (float(v) for v in coef)

    def height(self, x: float, y: float) -> float:
        return self.a + self.b * x + self.c * y

    def pitch_roll(self, yaw: float) -> tuple[float, float]:
        """Body pitch and roll (rad) that align the base with the plane (positive pitch = nose down)."""
        ds = self.b * np.cos(yaw) + self.c * np.sin(yaw)       # rise along the heading
        dl = -self.b * np.sin(yaw) + self.c * np.cos(yaw)      # rise to the left
        return float(-np.arctan(ds)), float(np.arctan(dl))

    def normal(self) -> np.ndarray:
        n = np.array([-self.b, -self.c, 1.0])
        return n / np.linalg.norm(n)
