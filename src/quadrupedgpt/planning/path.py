"""Paths on a grid: exact segment traversal, weighted length, descent of a travel-time field, and
shortcutting.

Continuous cell coordinates ``(r, c)`` put cell centres at integers; cell ``k`` spans
``[k - 1/2, k + 1/2)``. A straight segment's cost is ``∫ w ds`` with ``w = 1 / F`` piecewise constant
on cells, computed exactly from the segment's crossings of the grid lines.
"""

from __future__ import annotations

import math

import numpy as np

from quadrupedgpt.errors import PlanningError


def segment_cells(p: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cells ``(rows, cols)`` that segment p -> q passes through, and its length (cells) in each."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    d = q - p
    ts = [np.array([0.0, 1.0])]
    for k in range(2):
        if d[k] != 0:
            lo, hi = sorted((p[k], q[k]))
            lines = np.arange(math.floor(lo + 0.5), math.floor(hi + 0.5) + 1) + 0.5
            lines = lines[(lines > lo) & (lines < hi)]
            ts.append((lines - p[k]) / d[k])
    t = np.unique(np.concatenate(ts))
    mid = p + np.outer(0.5 * (t[:-1] + t[1:]), d)
    cells = np.floor(mid + 0.5).astype(np.int64)
    return cells[:, 0], cells[:, 1], np.diff(t) * float(np.hypot(*d))


def segment_ok(p: np.ndarray, q: np.ndarray, passable: np.ndarray) -> bool:
    """Whether every cell the segment touches is on the grid and passable."""
    r, c, _ = segment_cells(p, q)
    M, N = passable.shape
    if r.min() < 0 or c.min() < 0 or r.max() >= M or c.max() >= N:
        return False
    return bool(passable[r, c].all())


def segment_cost(p: np.ndarray, q: np.ndarray, weight: np.ndarray) -> float:
    """``∫ w ds`` along the segment in cells (times the cell size for metres); inf off the grid."""
    r, c, lengths = segment_cells(p, q)
    M, N = weight.shape
    if r.min() < 0 or c.min() < 0 or r.max() >= M or c.max() >= N:
        return math.inf
    return float(np.dot(weight[r, c], lengths))


def path_cost(path: np.ndarray, weight: np.ndarray) -> float:
    """Weighted length of a polyline (cells x weight)."""
    return float(sum(segment_cost(path[i], path[i + 1], weight) for i in range(len(path) - 1)))


def path_length(path: np.ndarray) -> float:
    """Euclidean length of a polyline, in cells."""
    return float(np.hypot(*np.diff(np.asarray(path, float), axis=0).T).sum()) if len(path) > 1 else 0.0


def _gradient_at(T: np.ndarray, r: int, c: int) -> tuple[float, float]:
    """(dT/dr, dT/dc) at cell (r, c): central differences where both neighbours are finite, else
    one-sided, else 0 (impassable neighbours hold inf). Computed per visited cell, not for the map."""
    M, N = T.shape
    t0 = float(T[r, c])
    out = []
    for (pr, pc), (mr, mc), n in (((r + 1, c), (r - 1, c), M), ((r, c + 1), (r, c - 1), N)):
        k = pr if pr != r else pc
        tp = float(T[pr, pc]) if k < n else math.inf
        tm = float(T[mr, mc]) if k - 2 >= 0 else math.inf
        if math.isfinite(tp) and math.isfinite(tm):
            out.append(0.5 * (tp - tm))
        elif math.isfinite(tp):
            out.append(tp - t0)
        elif math.isfinite(tm):
            out.append(t0 - tm)
        else:
            out.append(0.0)
    return out[0], out[1]


_NEIGHBOURS = [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)]


def descend(T: np.ndarray, passable: np.ndarray, start_rc: np.ndarray, goal_rc: np.ndarray,
            step_cells: float = 1.0, stop_cells: float = 1.5) -> np.ndarray:
    """Follow ``-grad T`` from ``start_rc`` to the source ``goal_rc`` (where T = 0); (N, 2) points.

    Gradient steps of ``step_cells`` must touch only passable cells and lower T; otherwise the path
    moves through cell centres to the lowest 8-neighbour (diagonals only between passable cells).
    """
    M, N = T.shape
    p = np.asarray(start_rc, float)
    goal = np.asarray(goal_rc, float)
    pts = [p.copy()]
    cur = (int(round(p[0])), int(round(p[1])))
    if not np.isfinite(T[cur]):
        raise PlanningError(f"descent starts on a cell that cannot reach the start: {cur}")
    for _ in range(8 * (M + N) * 4):
        cur = (int(round(p[0])), int(round(p[1])))
        if T[cur] == 0.0 or math.hypot(*(p - goal)) <= stop_cells:
            break
        g = np.array(_gradient_at(T, *cur))
        n = math.hypot(*g)
        if n > 0:
            q = p - step_cells * g / n
            qc = (int(round(q[0])), int(round(q[1])))
            if (0 <= qc[0] < M and 0 <= qc[1] < N and T[qc] < T[cur]
                    and passable[cur] and passable[qc]
                    and passable[cur[0], qc[1]] and passable[qc[0], cur[1]]):
                # a step of at most one cell stays in the 2 x 2 cells spanned by cur and qc
                p = q
                pts.append(p.copy())
                continue
        best, best_t = None, T[cur]
        for dr, dc in _NEIGHBOURS:
            nr, nc = cur[0] + dr, cur[1] + dc
            if not (0 <= nr < M and 0 <= nc < N) or T[nr, nc] >= best_t:
                continue
            if dr and dc and not (passable[cur[0] + dr, cur[1]] and passable[cur[0], cur[1] + dc]):
                continue
            best, best_t = (nr, nc), T[nr, nc]
        if best is None:
            raise PlanningError(f"path descent stuck at cell {cur} (T = {T[cur]:.3f})")
        if math.hypot(p[0] - cur[0], p[1] - cur[1]) > 1e-9:
            pts.append(np.array(cur, float))
        p = np.array(best, float)
        pts.append(p.copy())
    else:
        raise PlanningError("path descent did not reach the start within its step budget")
    if segment_ok(p, goal, passable):
        pts.append(goal.copy())
    return np.array(pts)


def shortcut(path: np.ndarray, passable: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """String pulling: replace sub-paths by straight segments that stay passable and cost no more."""
    n = len(path)
    if n < 3:
        return path
    # the descent's steps are short: cost each as its length times the mean weight of its end cells
    ends = np.floor(path + 0.5).astype(np.int64)
    w = weight[ends[:, 0], ends[:, 1]]
    seg = np.hypot(*np.diff(path, axis=0).T) * 0.5 * (w[:-1] + w[1:])
    cum = np.concatenate([[0.0], np.cumsum(seg)])

    def ok(i: int, j: int) -> bool:
        return (segment_ok(path[i], path[j], passable)
                and segment_cost(path[i], path[j], weight) <= cum[j] - cum[i] + 1e-9)

    out, i = [path[0]], 0
    while i < n - 1:
        lo, span = i + 1, 1  # i -> i + 1 is the original segment: always acceptable
        while i + 2 * span < n and ok(i, i + 2 * span):
            lo, span = i + 2 * span, 2 * span
        hi = min(i + 2 * span, n - 1)
        if hi > lo and ok(i, hi):
            lo = hi
        else:
            while hi - lo > 1:
                mid = (lo + hi) // 2
                lo, hi = (mid, hi) if ok(i, mid) else (lo, mid)
        out.append(path[lo])
        i = lo
    return np.array(out)
