"""Mapping accuracy against a world's ground truth: footprint IoU, instance counts, centroid errors.

Ground truth of instance g: the map cells that its footprint polygon overlaps (G_g), the occupancy
semantics of the map itself (a cell is marked when any seen surface point falls in it); exact, by the
separating-axis test between the convex polygon and each square cell (:func:`covered_cells`).
Each remembered instance p of category c is assigned to the ground-truth instance of category c it
overlaps most, |C_p ∩ G_g| (none: p is spurious). For each g with the assigned set A_g:

- IoU_g = |P_g ∩ G_g| / |P_g ∪ G_g| with P_g = ∪_{p in A_g} C_p;
- the count is exact when |A_g| = 1 (0: missed, > 1: split); a p that covers several g is charged to
  one, so the others count as missed (merged objects fail too);
- the centroid error is |mean of the cells of P_g - footprint centroid| (m), when A_g is not empty.

``filled`` variants first replace each remembered instance by the convex hull of its cells
(:func:`hull_cells`): a solid object seen from around shows only its outline, its inside (and for a
camera 0.34 m above the floor, every top above that height) is never observed, and furniture is
convex. A diagnostic of what a filling step in the mapper would give, not part of the checks.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from quadrupedgpt.mapping.geometry import MapGeometry
from quadrupedgpt.world.build import World
from quadrupedgpt.world.footprint import Footprint

IGNORED = frozenset({"floor", "wall"})
TERRAIN = frozenset({"grass", "gravel", "mattress", "stairs", "slope"})


@dataclass(frozen=True)
class InstanceScore:
    """One ground-truth instance: sizes in m, areas in cells."""

    world: str
    uid: int
    category: str
    kind: str          # "object" or "terrain"
    size_m: float      # largest extent of the footprint
    gt_cells: int
    n_pred: int
    iou: float
    iou_filled: float
    centroid_err_m: float | None

    @property
    def exact(self) -> bool:
        return self.n_pred == 1

    def as_dict(self) -> dict:
        return {**asdict(self), "exact": self.exact}


def covered_cells(polygon: np.ndarray, geometry: MapGeometry, centres: np.ndarray) -> np.ndarray:
    """Flat indices of the cells whose open square overlaps the convex ``polygon`` (world xy, m).

    Separating axes: the map's two axes u, v and every polygon edge normal n. On an axis a the cell
    projects to c.a +- (s/2)(|u.a| + |v.a|), the polygon to [min V.a, max V.a]; the two overlap
    (with positive length) on every axis iff the shapes overlap."""
    V = np.asarray(polygon, float)
    s = geometry.cell_size_m
    lo, hi = V.min(0) - s, V.max(0) + s
    flat = centres.reshape(-1, 2)
    cand = np.flatnonzero(np.all((flat >= lo) & (flat <= hi), axis=1))
    c = flat[cand]
    yaw = geometry.origin.yaw
    u, v = np.array([np.cos(yaw), np.sin(yaw)]), np.array([-np.sin(yaw), np.cos(yaw)])
    edges = np.roll(V, -1, axis=0) - V
    axes = np.vstack([u, v, np.c_[-edges[:, 1], edges[:, 0]]])
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    overlap = np.ones(len(c), bool)
    eps = 1e-9
    for a in axes:
        half = 0.5 * s * (abs(u @ a) + abs(v @ a))
        pa = V @ a
        ca = c @ a
        overlap &= (ca + half > pa.min() + eps) & (ca - half < pa.max() - eps)
    return cand[overlap]


def hull_cells(cells: np.ndarray, size_cells: int) -> np.ndarray:
    """Flat indices of the cells whose centres lie in the convex hull of an instance's cell centres
    (the instance itself when its cells are collinear)."""
    cells = np.asarray(cells, np.int64)
    r, c = np.divmod(cells, size_cells)
    pts = np.c_[c, r].astype(float)
    try:
        hull = ConvexHull(pts)
    except QhullError:
        return cells
    shape = Footprint(pts[hull.vertices], 0.0)
    gc, gr = np.meshgrid(np.arange(c.min(), c.max() + 1), np.arange(r.min(), r.max() + 1))
    inside = shape.contains(np.stack([gc, gr], axis=-1).astype(float))
    return gr[inside] * size_cells + gc[inside]


def score_world(world: World, geometry: MapGeometry, instances: dict, seen: set[int],
                centres: np.ndarray | None = None) -> tuple[list[InstanceScore], int]:
    """Scores of the ground-truth instances in ``seen`` (uids), and the number of spurious remembered
    instances. ``instances``: the memory's ``{id: Instance}`` (``category``, flat ``cells``)."""
    M = geometry.size_cells
    centres = geometry.cell_centres() if centres is None else centres
    gts = {u: world.instances[u] for u in sorted(seen) if world.instances[u].category not in IGNORED}
    gt_flat = {u: covered_cells(inst.footprint.polygon, geometry, centres) for u, inst in gts.items()}
    assigned: dict[int, list] = {u: [] for u in gts}
    spurious = 0
    for p in instances.values():
        overlaps = [(np.intersect1d(p.cells, gt_flat[u]).size, u) for u, g in gts.items() if g.category == p.category]
        best = max(overlaps, default=(0, None))
        if best[0] > 0:
            assigned[best[1]].append(p)
        else:
            spurious += 1
    scores = []
    for u, inst in gts.items():
        preds = assigned[u]
        raw = np.unique(np.concatenate([p.cells for p in preds])) if preds else np.zeros(0, np.int64)
        filled = np.unique(np.concatenate([hull_cells(p.cells, M) for p in preds])) if preds else raw
        gt = gt_flat[u]

        def iou(pred: np.ndarray, gt: np.ndarray = gt) -> float:
            union = np.union1d(pred, gt).size
            return float(np.intersect1d(pred, gt).size / union) if union else 0.0

        err = None
        if raw.size:
            rc = np.stack(np.divmod(raw, M), axis=1).mean(axis=0)
            err = float(np.linalg.norm(geometry.rc_to_world(rc) - inst.footprint.centroid_xy))
        scores.append(InstanceScore(world.name, u, inst.category, "terrain" if inst.category in TERRAIN else "object",
                                    inst.footprint.max_extent_m, int(gt.size), len(preds), iou(raw), iou(filled), err))
    return scores, spurious


def category_iou(scores: list[InstanceScore], filled: bool = False) -> dict[str, float]:
    """Per category, the mean instance IoU over all scored instances of that category."""
    out: dict[str, list[float]] = {}
    for s in scores:
        out.setdefault(s.category, []).append(s.iou_filled if filled else s.iou)
    return {c: float(np.mean(v)) for c, v in sorted(out.items())}
