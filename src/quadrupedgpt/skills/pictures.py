"""Stills of the simulated skills and a labelled contact sheet (``docs/img/skills.png``).

``python -m quadrupedgpt.skills.pictures out.png`` runs a fixed sequence of skills on the MuJoCo Go2,
renders frames at ``fps`` while each runs, and keeps for each the frame where its motion is most
pronounced (most nose-up for sit, highest paw, largest roll, lowest body, the end for stand_up), seen
from the robot's right side (the shake from the front).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from quadrupedgpt.render import Renderer, TrackingCamera
from quadrupedgpt.skills.measure import BodyMeasure
from quadrupedgpt.skills.sim_runner import SimSkillConfig, SimSkillRunner, standing_sim

# the score a frame gets for each skill: the most telling frame has the highest score
SCORES: dict[str, Callable[[BodyMeasure], float]] = {
    "sit_down": lambda m: -m.pitch_rad,
    "squat_down": lambda m: -m.height_m,
    "lift_up_paw": lambda m: float(m.foot_heights_m[1]),
    "greet": lambda m: float(m.foot_heights_m[1]),
    "shake_body": lambda m: abs(m.roll_rad),
    "stand_up": lambda m: m.time_s,
}
FRONT_VIEW = {"shake_body"}   # a roll shows best from the front; the rest from the right side
SEQUENCE = ("sit_down", "lift_up_paw", "stand_up", "squat_down", "stand_up", "lift_up_paw", "shake_body",
            "greet")


def skill_stills(sequence: Sequence[str] = SEQUENCE, width: int = 400, height: int = 300,
                 fps: float = 10.0) -> list[tuple[str, np.ndarray, bool]]:
    """(label, RGB frame, ok) for each skill of ``sequence``, run in order on one simulated Go2."""
    sim = standing_sim()
    side = TrackingCamera(distance_m=1.2, azimuth_deg=110.0, elevation_deg=-20.0)
    front = TrackingCamera(distance_m=1.3, azimuth_deg=180.0, elevation_deg=-15.0)
    out: list[tuple[str, np.ndarray, bool]] = []
    best: dict[str, object] = {}
    with Renderer(sim.model, sim.data, width, height, side) as side_view, \
            Renderer(sim.model, sim.data, width, height, front) as front_view:
        def grab(_sim: object) -> None:
            if "skill" not in best:
                return
            score = SCORES[str(best["skill"])](runner.measure())
            if "score" not in best or score > best["score"]:  # type: ignore[operator]
                view = front_view if best["skill"] in FRONT_VIEW else side_view
                best.update(score=score, frame=view.frame())

        runner = SimSkillRunner(sim, SimSkillConfig(callback_hz=fps), on_step=grab)
        runner.hold(0.5)
        for name in sequence:
            best.clear()
            best["skill"] = name
            before = runner.posture()
            result = runner.run(name, {})
            label = f"{name} (from {before.value if before else '?'})" + ("" if result.ok else " FAILED")
            out.append((label, best["frame"], result.ok))  # type: ignore[arg-type]
    return out


def contact_sheet(stills: Sequence[tuple[str, np.ndarray, bool]], columns: int = 4) -> Image.Image:
    """Tile the stills in a grid with their labels."""
    h, w = stills[0][1].shape[:2]
    rows = -(-len(stills) // columns)
    sheet = Image.new("RGB", (columns * w, rows * (h + 22)), "white")
    draw = ImageDraw.Draw(sheet)
    for i, (label, frame, ok) in enumerate(stills):
        x, y = (i % columns) * w, (i // columns) * (h + 22)
        sheet.paste(Image.fromarray(frame), (x, y + 22))
        draw.text((x + 6, y + 5), f"{i + 1}. {label}", fill=(0, 0, 0) if ok else (200, 0, 0))
    return sheet


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="PNG path of the contact sheet")
    args = parser.parse_args(argv)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    contact_sheet(skill_stills()).save(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
