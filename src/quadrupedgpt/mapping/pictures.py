"""Pictures of the semantic map, the cost map and a path (like the paper's figures). Drawing only:
nothing here feeds back into mapping or planning.

Images are drawn with north (map +y) up and east (map +x, the start heading) to the right.
"""

from __future__ import annotations

import zlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from quadrupedgpt.mapping.instance_map import InstanceMap

UNKNOWN = (245, 245, 245)
FREE = (215, 215, 215)
OBSTACLE = (90, 90, 90)


#: a fixed colour per category the shipped worlds hold, so that every run draws a category alike
FIXED_COLOURS: dict[str, tuple[int, int, int]] = {
    "bed": (148, 103, 189), "mattress": (197, 176, 213), "grass": (44, 160, 44), "gravel": (140, 86, 75),
    "stairs": (255, 127, 14), "slope": (255, 187, 120), "clothes": (31, 119, 180), "sofa": (214, 39, 40),
    "table": (188, 189, 34), "chair": (219, 219, 141), "plant": (152, 223, 138), "cabinet": (196, 156, 148),
    "ball": (227, 119, 194), "box": (247, 182, 210), "wall": (60, 60, 60), "door": (127, 127, 127),
    "floor": (199, 199, 199), "person": (23, 190, 207),
}


def category_colour(name: str) -> tuple[int, int, int]:
    """The RGB colour of ``name``: :data:`FIXED_COLOURS`, else one of matplotlib's tab20 chosen by a
    checksum of the name (the same in every run and process)."""
    if name in FIXED_COLOURS:
        return FIXED_COLOURS[name]
    from matplotlib import colormaps

    return tuple(int(255 * v) for v in colormaps["tab20"](zlib.crc32(name.encode()) % 20)[:3])


def category_colours(categories: Sequence[str]) -> dict[str, tuple[int, int, int]]:
    """The colour of each category (:func:`category_colour`): fixed per name, whatever the order."""
    return {c: category_colour(c) for c in categories}


def semantic_rgb(instance_map: InstanceMap, min_obstacle_voxels: int = 1) -> np.ndarray:
    """(M, M, 3) uint8 top-down picture (row 0 = south): unknown, free, obstacles, then categories
    in channel order (later ones on top), past positions dark blue, the robot red."""
    img = np.empty(instance_map.shape + (3,), np.uint8)
    img[:] = UNKNOWN
    img[instance_map.explored] = FREE
    img[instance_map.obstacles(min_obstacle_voxels)] = OBSTACLE
    for name, colour in category_colours(instance_map.categories).items():
        img[instance_map.labelled(name)] = colour
    img[instance_map.past] = (30, 40, 140)
    img[instance_map.current] = (220, 20, 20)
    return img


def save_map_figure(path: str | Path, instance_map: InstanceMap, cost: np.ndarray | None = None,
                    path_rc: np.ndarray | None = None, title: str = "",
                    crop_to_explored: bool = True) -> Path:
    """Write a PNG: the semantic map (with a legend) and, if given, the cost map; the path drawn on both."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    panels = 2 if cost is not None else 1
    fig, axes = plt.subplots(1, panels, figsize=(6.2 * panels, 6), squeeze=False)
    sem = semantic_rgb(instance_map)
    extent = None
    if crop_to_explored and instance_map.explored.any():
        rr, cc = np.nonzero(instance_map.explored)
        pad = 10
        extent = (max(cc.min() - pad, 0), min(cc.max() + pad, sem.shape[1] - 1),
                  max(rr.min() - pad, 0), min(rr.max() + pad, sem.shape[0] - 1))
    axes[0, 0].imshow(sem, origin="lower", interpolation="nearest")
    axes[0, 0].set_title("semantic instance map")
    colours = category_colours(instance_map.categories)
    handles = [Patch(color=np.array(c) / 255, label=n) for n, c in colours.items()]
    handles += [Patch(color=np.array(OBSTACLE) / 255, label="obstacle"), Patch(color=np.array(FREE) / 255,
                label="explored")]
    axes[0, 0].legend(handles=handles, loc="upper left", fontsize=7, framealpha=0.8)
    if cost is not None:
        shown = np.ma.masked_where(cost >= 1.0, cost)
        cmap = matplotlib.colormaps["viridis"].with_extremes(bad=(0.1, 0.1, 0.1))
        im = axes[0, 1].imshow(shown, origin="lower", cmap=cmap, vmin=0, vmax=1, interpolation="nearest")
        axes[0, 1].set_title("cost map (black = impassable)")
        fig.colorbar(im, ax=axes[0, 1], fraction=0.046, pad=0.04, label="cost")
    for ax in axes[0]:
        if path_rc is not None and len(path_rc):
            ax.plot(path_rc[:, 1], path_rc[:, 0], "-", color="orangered", lw=2)
            ax.plot(path_rc[0, 1], path_rc[0, 0], "o", color="white", mec="k", ms=7)
            ax.plot(path_rc[-1, 1], path_rc[-1, 0], "*", color="gold", mec="k", ms=14)
        if extent is not None:
            ax.set_xlim(extent[0], extent[1])
            ax.set_ylim(extent[2], extent[3])
        ax.set_xlabel("cells east (5 cm)")
        ax.set_ylabel("cells north")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
