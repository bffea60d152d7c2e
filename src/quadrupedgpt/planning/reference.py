"""A reference optimum for grid costs: Dijkstra over straight moves to every cell offset ``(dr, dc)``
with ``max(|dr|, |dc|) <= radius`` and ``gcd = 1``, each move costed exactly as ``∫ w ds`` over the
cells it crosses (:func:`~quadrupedgpt.planning.path.segment_cost`) and forbidden if it touches an
impassable cell. Radius 4 gives 48 directions at most 14 degrees apart, so the result lies within
about 1 % above the continuous optimum. Slow (seconds on 400 x 400); for tests and benchmarks only.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from quadrupedgpt.errors import PlanningError
from quadrupedgpt.planning.path import segment_cells


def _offsets(radius: int) -> list[tuple[int, int]]:
    return [(dr, dc) for dr in range(-radius, radius + 1) for dc in range(-radius, radius + 1)
            if (dr or dc) and math.gcd(abs(dr), abs(dc)) == 1]


def reference_path(weight: np.ndarray, start: tuple[int, int], goal: tuple[int, int],
                   radius: int = 4) -> tuple[float, np.ndarray]:
    """Least ``∫ w ds`` (in cells) from cell ``start`` to cell ``goal`` and its cells ``(K, 2)``;
    ``w = inf`` marks impassable. Raises :class:`PlanningError` if the goal cannot be reached."""
    w = np.asarray(weight, float)
    M, N = w.shape
    idx = np.arange(M * N).reshape(M, N)
    rows, cols, vals = [], [], []
    for dr, dc in _offsets(radius):
        r, c, lengths = segment_cells(np.zeros(2), np.array([dr, dc], float))
        # every cell (i, j) whose move lands on the grid
        i0, i1 = max(0, -dr), min(M, M - dr)
        j0, j1 = max(0, -dc), min(N, N - dc)
        total = np.zeros((i1 - i0, j1 - j0))
        for rr, cc, ln in zip(r, c, lengths):
            total += ln * w[i0 + rr:i1 + rr, j0 + cc:j1 + cc]
        ok = np.isfinite(total)
        rows.append(idx[i0:i1, j0:j1][ok])
        cols.append(idx[i0 + dr:i1 + dr, j0 + dc:j1 + dc][ok])
        vals.append(total[ok])
    edges = (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols)))
    graph = coo_matrix(edges, shape=(M * N, M * N))
    dist, pred = dijkstra(graph.tocsr(), indices=idx[start], return_predecessors=True)
    d = float(dist[idx[goal]])
    if not math.isfinite(d):
        raise PlanningError(f"reference: cell {goal} cannot be reached from {start}")
    chain = [idx[goal]]
    while chain[-1] != idx[start]:
        chain.append(pred[chain[-1]])
    return d, np.array(np.divmod(np.array(chain[::-1]), N)).T


def reference_cost(weight: np.ndarray, start: tuple[int, int], goal: tuple[int, int],
                   radius: int = 4) -> float:
    """Least ``∫ w ds`` (in cells) from cell ``start`` to cell ``goal``; ``w = inf`` marks impassable.

    Raises :class:`PlanningError` if the goal cannot be reached.
    """
    return reference_path(weight, start, goal, radius)[0]
