"""Frontiers: the border of the explored area where it meets the unknown.

A frontier cell is explored, passable, and 4-adjacent to an unexplored cell (the map's own edge is
not unknown). Groups of fewer than ``min_cells`` connected frontier cells are noise and dropped. The
nearest frontier, in travel time, is the exploration goal; the planner picks it by planning to the
whole frontier set at once.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage


def frontier_mask(explored: np.ndarray, passable: np.ndarray, min_cells: int = 5) -> np.ndarray:
    """(M, M) bool frontier cells of an explored mask (see module docstring)."""
    explored = np.asarray(explored, bool)
    unknown = ~explored
    near_unknown = np.zeros_like(explored)
    near_unknown[1:, :] |= unknown[:-1, :]
    near_unknown[:-1, :] |= unknown[1:, :]
    near_unknown[:, 1:] |= unknown[:, :-1]
    near_unknown[:, :-1] |= unknown[:, 1:]
    front = explored & passable & near_unknown
    if min_cells > 1 and front.any():
        labels, n = ndimage.label(front, np.ones((3, 3), bool))
        sizes = np.bincount(labels.ravel(), minlength=n + 1)
        front &= sizes[labels] >= min_cells
    return front
