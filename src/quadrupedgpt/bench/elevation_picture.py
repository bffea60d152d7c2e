"""A picture of the elevation map beside the true terrain while the Go2 climbs the upward stairs.

    python -m quadrupedgpt.bench.elevation_picture docs/img/elevation_map_stairs.png

Walks the expert preset on ``upward_stairs`` (seed 0) on the robot's own senses (as
:mod:`quadrupedgpt.bench.elevation`) and takes the map at ``--time`` s: the map as fused (unobserved
cells grey), the true heights, the error of the observed cells, and a profile along the robot's path
(true ground, the controller's filled query, the observed cells).
"""

from __future__ import annotations

import argparse
import copy

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from quadrupedgpt.bench.elevation import MappedRunConfig, run_mapped_episode


def snapshot(terrain_name: str = "upward_stairs", seed: int = 0, at_s: float = 2.5,
             config: MappedRunConfig | None = None) -> dict:
    """The map, the truth and the robot at the first depth frame at or after ``at_s``."""
    shot: dict = {}

    def grab(sim, mapper, terrain) -> None:
        if shot or sim.time_s < at_s:
            return
        m = mapper.map
        xs, ys = m.cell_centers()
        X, Y = np.meshgrid(xs, ys)
        state = sim.state()
        frozen = copy.deepcopy(m)
        shot.update(time_s=sim.time_s, xs=xs, ys=ys, height=np.where(m.observed, m.height, np.nan),
                    assumed=m.assumed.copy(), truth=terrain.height_at(X, Y),
                    base=state.base_pos.copy(), feet=state.foot_pos.copy(), ground=frozen.filled_height_at,
                    observed_at=frozen.observed_at, true_fn=terrain.height_at)

    run = run_mapped_episode(terrain_name, seed, config or MappedRunConfig(), on_frame=grab)
    shot["run"] = run
    return shot


def draw(shot: dict, path: str) -> None:
    xs, ys, h, truth = shot["xs"], shot["ys"], shot["height"], shot["truth"]
    ext = [xs[0], xs[-1], ys[0], ys[-1]]
    lo, hi = np.nanmin(truth), np.nanmax(truth)
    fig, ax = plt.subplots(2, 2, figsize=(11, 9))
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_bad("0.8")
    for a, img, title in ((ax[0, 0], h, f"map at t = {shot['time_s']:.2f} s (grey: unobserved; pink: assumed)"),
                          (ax[0, 1], truth, "true terrain")):
        im = a.imshow(img, origin="lower", extent=ext, cmap=cmap, vmin=lo, vmax=hi)
        fig.colorbar(im, ax=a, label="height (m)")
        a.set_title(title, fontsize=10)
    pink = np.zeros((*h.shape, 4))
    pink[shot["assumed"]] = (1.0, 0.75, 0.8, 1.0)
    ax[0, 0].imshow(pink, origin="lower", extent=ext)
    err = h - truth
    im = ax[1, 0].imshow(err, origin="lower", extent=ext, cmap="coolwarm", vmin=-0.05, vmax=0.05)
    fig.colorbar(im, ax=ax[1, 0], label="map - truth (m)")
    seen = np.isfinite(err)
    ax[1, 0].set_title(f"error of observed cells (RMSE {np.sqrt(np.nanmean(err ** 2)) * 100:.1f} cm, "
                       f"{seen.mean() * 100:.0f} % of the 4 m map observed)", fontsize=10)
    for a in (ax[0, 0], ax[0, 1], ax[1, 0]):
        a.plot(*shot["base"][:2], "r+", ms=12)
        a.plot(shot["feet"][:, 0], shot["feet"][:, 1], "r.", ms=6)
        a.set_xlabel("x (m)")
        a.set_ylabel("y (m)")
    bx, by = shot["base"][:2]
    x = np.linspace(bx - 1.0, bx + 2.0, 600)
    y = np.full_like(x, by)
    p = ax[1, 1]
    p.plot(x, shot["true_fn"](x, y), "k-", lw=2, label="true ground")
    p.plot(x, shot["ground"](x, y), "C1-", lw=1.2, label="filled map (the controller's query)")
    obs = shot["observed_at"](x, y)
    p.plot(x[obs], shot["ground"](x[obs], y[obs]), "C0.", ms=3, label="observed cells")
    p.plot(shot["feet"][:, 0], shot["feet"][:, 2] - 0.022, "rv", label="feet")
    p.axvline(bx, color="r", lw=0.8, ls=":")
    p.set_xlabel("x along the robot's centre line (m)")
    p.set_ylabel("height (m)")
    p.legend(fontsize=8, loc="upper left")
    p.set_title("profile through the base", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", help="PNG to write")
    ap.add_argument("--terrain", default="upward_stairs")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time", type=float, default=2.5, help="simulated time of the snapshot (s)")
    args = ap.parse_args(argv)
    shot = snapshot(args.terrain, args.seed, args.time)
    if "height" not in shot:
        raise SystemExit(f"the episode ended before t = {args.time} s")
    draw(shot, args.out)
    print(f"wrote {args.out}: t = {shot['time_s']:.2f} s, base at {np.round(shot['base'], 2).tolist()}")


if __name__ == "__main__":
    main()
