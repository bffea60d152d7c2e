"""Stills of a ``quadrupedgpt run`` video, one at the end of each skill, labelled from the trace:
``python scripts/agent_stills.py OUT_DIR [OUT.png]`` (OUT_DIR holds run.mp4 and trace.jsonl)."""

from __future__ import annotations

import sys
from pathlib import Path

import imageio.v2 as imageio
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from quadrupedgpt.agent.trace import read_trace

FPS = 25.0


def stills(run_dir: Path, out: Path, cols: int = 3) -> Path:
    events = read_trace(run_dir / "trace.jsonl")
    skills = [e for e in events if e["kind"] == "skill" and e.get("end_s") is not None]
    reader = imageio.get_reader(run_dir / "run.mp4")
    n = reader.count_frames()
    t0 = skills[0]["start_s"] if skills else 0.0
    shots = [("start", 0)] + [((f"{i + 1}. {s['name']}{'' if s['ok'] else ' (failed)'}"
                               f"{' [' + s['role'] + ']' if s['role'] != 'plan' else ''}"),
                               min(n - 1, round((s["end_s"] - t0) * FPS) - 1)) for i, s in enumerate(skills)]
    rows = -(-len(shots) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.4 * cols, 3.4 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, (label, k) in zip(axes.ravel(), shots):
        ax.imshow(reader.get_data(max(k, 0)))
        ax.set_title(f"{label}  (t = {max(k, 0) / FPS:.1f} s)", fontsize=11)
    instruction = next((e["text"] for e in events if e["kind"] == "instruction"), "")
    fig.suptitle(f"\"{instruction}\"", fontsize=12)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=70)
    plt.close(fig)
    return out


if __name__ == "__main__":
    run_dir = Path(sys.argv[1])
    print(stills(run_dir, Path(sys.argv[2]) if len(sys.argv) > 2 else run_dir / "stills.png"))
