"""Draw the data-flow picture of docs/how_it_works.md: ``python scripts/dataflow_figure.py [OUT.png]``."""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

COLOURS = {"reason": "#f6d8ae", "agent": "#cfe3f7", "skill": "#d9ead3", "nav": "#e8dcf2", "robot": "#eeeeee",
           "out": "#fff2cc"}

# name: (x, y, w, h, text, colour key); units: the axes' 0..16 x 0..10
BOXES = {
    "instr": (0.2, 8.4, 2.4, 1.1, "instruction\n(CLI, chat, Python)", "out"),
    "reasoner": (3.3, 8.2, 3.6, 1.5, ("Reasoner (offline or LMM endpoint)\ndecompose → plan_instruction\n"
                 "validated SkillCalls"), "reason"),
    "agent": (7.7, 8.2, 3.6, 1.5, ("Agent (agent/core.py)\nskills in order, posture repair,\nfall recovery, "
              "bounded re-plan"), "agent"),
    "trace": (12.2, 8.6, 3.5, 0.9, "trace.jsonl · summary · video\nsemantic + cost map PNGs", "out"),
    "runner": (7.7, 5.9, 3.6, 1.4, "SkillRunner\nSimSkillRunner | RealSkillRunner\nmeasured SkillResult", "skill"),
    "posture": (12.2, 6.1, 3.5, 1.1, "posture skills: sit, stand, squat,\npaw, shake, greet, speaking", "skill"),
    "nav": (3.3, 5.9, 3.6, 1.4, ("navigate_to(instruction)\nparse_goal → goal, through, avoid\n"
            "assign_costs → cost per category"), "nav"),
    "camera": (0.2, 3.3, 2.6, 1.2, "head camera\nRGB-D + pose (5 Hz)", "nav"),
    "seg": (3.3, 3.3, 2.6, 1.2, "segmenter\noracle | CLIPSeg\nopen-vocab masks", "nav"),
    "map": (6.4, 3.3, 3.0, 1.2, "mapping\n2D instance map (5 cm)\n+ instance memory", "nav"),
    "plan": (9.9, 3.3, 3.2, 1.2, "navigator\nglobal: goal or frontier\nlocal: cost map + FMM", "nav"),
    "lss": (13.4, 3.3, 2.5, 1.2, "LSS gaits (adaptation/)\nlocate · sample · simulate\n· select; local or Ray", "reason"),
    "ctrl": (9.9, 0.6, 3.2, 1.3, "MPC locomotion controller\nvelocity (vx, vy, wz)\n+ behaviour parameters", "robot"),
    "robot": (4.6, 0.6, 3.6, 1.3, "robot\nMuJoCo Go2 (sim) or real Go2\n(SportClient, RealSense)", "robot"),
}

# (from, to, label, from side, to side)
ARROWS = [
    ("instr", "reasoner", "", "r", "l"), ("reasoner", "agent", "Plan", "r", "l"),
    ("agent", "reasoner", "re-plan", "tl", "tr"), ("agent", "trace", "events", "r", "l"),
    ("agent", "runner", "run(name, args)", "b", "t"), ("runner", "agent", "SkillResult", "tr", "br"),
    ("runner", "posture", "", "r", "l"), ("runner", "nav", "", "l", "r"),
    ("nav", "seg", "categories", "b", "t"), ("camera", "seg", "", "r", "l"), ("seg", "map", "masks", "r", "l"),
    ("map", "plan", "map", "r", "l"), ("nav", "plan", "goal, costs", "br", "tl"),
    ("plan", "ctrl", "waypoint → velocity", "b", "t"), ("lss", "ctrl", "params for the terrain underfoot", "b", "r"),
    ("ctrl", "robot", "torques (50 Hz MPC)", "l", "r"), ("robot", "camera", "images, pose", "l", "b"),
]


def _anchor(box: tuple, side: str) -> tuple[float, float]:
    x, y, w, h = box[:4]
    pts = {"l": (x, y + h / 2), "r": (x + w, y + h / 2), "t": (x + w / 2, y + h), "b": (x + w / 2, y),
           "tl": (x + w * 0.25, y + h), "tr": (x + w * 0.75, y + h), "bl": (x + w * 0.25, y),
           "br": (x + w * 0.75, y)}
    return pts[side]


def draw(out: Path) -> Path:
    fig, ax = plt.subplots(figsize=(16, 10))
    ax.set_xlim(0, 16)
    ax.set_ylim(0, 10)
    ax.axis("off")
    for x, y, w, h, text, key in BOXES.values():
        ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.05,rounding_size=0.15",
                                    fc=COLOURS[key], ec="#555555", lw=1.2))
        ax.text(x + w / 2, y + h / 2, text, ha="center", va="center", fontsize=10.5)
    for a, b, label, sa, sb in ARROWS:
        p, q = _anchor(BOXES[a], sa), _anchor(BOXES[b], sb)
        bend = 0.25 if (a, b) in {("agent", "reasoner"), ("runner", "agent"), ("robot", "camera")} else 0.0
        ax.add_patch(FancyArrowPatch(p, q, arrowstyle="-|>", mutation_scale=16, lw=1.4, color="#333333",
                                     connectionstyle=f"arc3,rad={bend}"))
        if label:
            mx, my = (p[0] + q[0]) / 2, (p[1] + q[1]) / 2
            ax.text(mx, my + 0.15, label, ha="center", va="bottom", fontsize=9, color="#1f4e79",
                    bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1})
    ax.text(0.2, 1.6, "closed navigation loop (navigation/):\ncamera → masks → map → plan → walk, 5 Hz",
            fontsize=10, style="italic", color="#5b3f78")
    ax.set_title("QuadrupedGPT: data flow from an instruction to the robot", fontsize=14)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out


if __name__ == "__main__":
    print(draw(Path(sys.argv[1] if len(sys.argv) > 1 else "docs/img/dataflow.png")))
