"""Summary, bad-input checks and the Markdown report of ``quadrupedgpt bench mapping``."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from quadrupedgpt.bench.mapping_metrics import InstanceScore, category_iou
from quadrupedgpt.errors import QuadrupedGPTError

TARGETS = {"category_iou_min": 0.8, "count_exact_frac": 0.9, "centroid_median_m": 0.10,
           "update_median_ms": 20.0, "min_object_size_m": 0.3}


def check_bad_input() -> list[dict]:
    """Feed the mapper and the oracle bad frames; each case's outcome is "error" (a clear
    QuadrupedGPTError), "handled" (a valid, empty result) or "crash" (anything else)."""
    from quadrupedgpt.mapping.mapper import Mapper, robot_pose_from_camera
    from quadrupedgpt.perception.camera import Camera
    from quadrupedgpt.perception.camera_pose import pose_from_yaw_pitch
    from quadrupedgpt.perception.oracle import OracleSegmenter
    from quadrupedgpt.world.scenarios import make_world

    world = make_world("bed_grass_clothes")
    model = world.build()
    pose = pose_from_yaw_pitch((1.0, 3.0, 0.34), 0.0, np.deg2rad(15.0))
    with Camera(model, world.label_table(model), width=80, height=60) as cam:
        frame = cam.render(cam_to_world=pose)
    oracle = OracleSegmenter()
    masks = oracle.segment(frame, ["bed", "grass"])
    far = pose.copy()
    far[:3, 3] += [100.0, 0.0, 0.0]

    def fresh() -> Mapper:
        return Mapper.at_start(robot_pose_from_camera(pose))

    def unknown() -> str:
        m = oracle.segment(frame, ["unicorn"])
        u = fresh().update(frame, m)
        return f"empty mask ({int(m['unicorn'].sum())} px), {len(u.instance_ids)} instances"

    cases: dict[str, Callable[[], object]] = {
        "all-NaN depth": lambda: fresh().update(dataclasses.replace(frame, depth=np.full_like(frame.depth, np.nan)), masks),
        "empty (all-zero) depth": lambda: fresh().update(dataclasses.replace(frame, depth=np.zeros_like(frame.depth)), masks),
        "depth of the wrong shape": lambda: fresh().update(dataclasses.replace(frame, depth=frame.depth[:10]), masks),
        "unknown category name": unknown,
        "camera pose 100 m off the map": lambda: fresh().update(dataclasses.replace(frame, cam_to_world=far), masks),
        "NaN camera pose": lambda: fresh().update(dataclasses.replace(frame, cam_to_world=np.full((4, 4), np.nan)), masks),
    }
    out = []
    for name, fn in cases.items():
        try:
            result = fn()
            out.append({"case": name, "outcome": "handled", "message": str(result)})
        except QuadrupedGPTError as exc:
            out.append({"case": name, "outcome": "error", "message": f"{type(exc).__name__}: {exc}"})
        except Exception as exc:  # noqa: BLE001 - the point is to report crashes, not hide them
            out.append({"case": name, "outcome": "crash", "message": f"{type(exc).__name__}: {exc}"})
    return out


def _ms(values: list[float]) -> dict[str, float]:
    a = 1000.0 * np.asarray(values or [np.nan])
    return {"median": float(np.median(a)), "p90": float(np.percentile(a, 90))}


def summarise(scores: list[InstanceScore], spurious: int, unseen: int, frames: int,
              times: dict[str, list[float]], bad_input: list[dict]) -> dict:
    """Aggregate numbers and the pass/fail checks against :data:`TARGETS`."""
    objs = [s for s in scores if s.kind == "object" and s.size_m > TARGETS["min_object_size_m"]]
    terrain = [s for s in scores if s.kind == "terrain"]
    iou, iou_f = category_iou(objs), category_iou(objs, filled=True)
    errs = [s.centroid_err_m for s in objs if s.centroid_err_m is not None]
    exact = float(np.mean([s.exact for s in objs])) if objs else 0.0
    median_err = float(np.median(errs)) if errs else float("nan")
    lat = {k: _ms(v) for k, v in times.items()}
    checks = {
        "per-category IoU >= 0.8 (objects > 0.3 m)": bool(iou) and min(iou.values()) >= TARGETS["category_iou_min"],
        "instance count exact for >= 90 %": exact >= TARGETS["count_exact_frac"],
        "median centroid error <= 10 cm": median_err <= TARGETS["centroid_median_m"],
        "map update <= 20 ms (median)": lat["update"]["median"] <= TARGETS["update_median_ms"],
        "bad input answered clearly": all(c["outcome"] != "crash" for c in bad_input),
    }
    return {"frames": frames, "objects_scored": len(objs), "terrain_scored": len(terrain), "unseen": unseen,
            "spurious": spurious, "category_iou": iou, "category_iou_filled": iou_f,
            "category_n": {c: sum(s.category == c for s in objs) for c in iou},
            "terrain_iou": category_iou(terrain), "count_exact_frac": exact,
            "split": sum(s.n_pred > 1 for s in objs), "missed": sum(s.n_pred == 0 for s in objs),
            "centroid_median_m": median_err, "latency_ms": lat, "bad_input": bad_input,
            "checks": checks, "pass": all(checks.values())}


def render_markdown(s: dict, command: str) -> str:
    """The report as Markdown."""
    lines = ["# Mapping benchmark: 2D instance map vs ground truth", "", f"Command: `{command}`", "",
             (f"{s['frames']} frames; {s['objects_scored']} objects > 0.3 m and {s['terrain_scored']} terrain "
             f"patches scored; {s['unseen']} instances never seen; {s['spurious']} spurious map instances."), "",
             "| category | objects | IoU | IoU, convex hull |", "|---|---|---|---|"]
    for c, v in s["category_iou"].items():
        lines.append(f"| {c} | {s['category_n'][c]} | {v:.3f} | {s['category_iou_filled'][c]:.3f} |")
    for c, v in s["terrain_iou"].items():
        lines.append(f"| {c} (terrain) | | {v:.3f} | |")
    lat = s["latency_ms"]
    lines += ["", (f"Instance count exact: {100 * s['count_exact_frac']:.1f} % ({s['split']} split, "
              f"{s['missed']} missed or merged). Median centroid error: {100 * s['centroid_median_m']:.1f} cm."), "",
              "| step per frame | median ms | p90 ms |", "|---|---|---|"]
    lines += [f"| {k} | {v['median']:.1f} | {v['p90']:.1f} |" for k, v in lat.items()]
    lines += ["", "| bad input | outcome | message |", "|---|---|---|"]
    lines += [f"| {c['case']} | {c['outcome']} | {c['message'].splitlines()[0][:120]} |" for c in s["bad_input"]]
    lines += ["", "| check | result |", "|---|---|"]
    lines += [f"| {k} | {'pass' if v else 'FAIL'} |" for k, v in s["checks"].items()]
    lines += ["", ("IoU: mean over instances of |P ∩ G| / |P ∪ G| on 5 cm cells (G: the cells the footprint "
              "overlaps, the map's own occupancy semantics). \"Convex hull\" replaces each remembered instance by "
              "the convex hull of its cells first (the inside of a solid object is never observed): what a filling step "
              "in the mapper would give; the checks use the plain IoU."), ""]
    return "\n".join(lines)
