"""The agent benchmark's Markdown report."""

from __future__ import annotations

import argparse
import math
import os
import platform
from pathlib import Path
from typing import Any


def _rate(rows: list[dict[str, Any]]) -> str:
    k = sum(r["success"] for r in rows)
    return f"{k}/{len(rows)}" + (f" ({100 * k / len(rows):.0f} %)" if rows else "")


def _crossed(rows: list[dict[str, Any]]) -> str:
    """How many episodes crossed every ``through`` category (ground truth: entered and exited)."""
    k = sum(bool(r.get("through")) and all(t["crossed"] for t in r["through"].values()) for r in rows)
    return f"{k}/{len(rows)}"


def _through_cell(through: dict[str, dict[str, Any]] | None) -> str:
    return ", ".join(f"{c} {'crossed' if t['crossed'] else 'not crossed'} ({t['share']:.0%})"
                     for c, t in (through or {}).items()) or "-"


def _cell(text: Any) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def code_version() -> str:
    """The git commit of the code that ran, with ``+changes`` when the work tree differs (or "unknown")."""
    import subprocess

    root = Path(__file__).resolve().parents[3]
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no", "src"],
                               capture_output=True, text=True, timeout=10, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head + (" +uncommitted changes under src/" if dirty else "")


def write_report(rows: list[dict[str, Any]], out_dir: Path, wall_s: float, args: argparse.Namespace) -> Path:
    """Write ``agent.md``: success rates, then one line per episode."""
    example = [r for r in rows if r["id"] == "example"]
    shipped = [r for r in rows if r["id"] != "example"]
    kinds = sorted({r.get("kind", "shipped") for r in shipped})
    tasks = f"`{args.tasks}`" if getattr(args, "tasks", None) else "shipped (`bench/data/agent_tasks.jsonl`)"
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    lines = [
        "# Agent benchmark",
        "",
        ("`quadrupedgpt bench agent` — the whole agent (offline reasoner, oracle segmenter, "
        f"gaits: {args.gaits}) on the simulated Go2: instruction → plan → skills with feedback → judged "
        "against the simulator's ground truth (skills done in order, final posture measured from the body, "
        "base within 0.5 m of the target object's footprint; for impossible tasks: a clear stop)."),
        "",
        "| set | success |",
        "|---|---|",
        f"| paper's example task, `bed_grass_clothes`, {len(example)} seeds (target ≥ 9/10) | {_rate(example)} |",
        f"| example: the walked path crossed the bed and the grass (entered and exited, ground truth; target ≥ 8/10) | {_crossed(example)} |",
        f"| tasks {tasks}, all | {_rate(shipped)} |",
        *(f"| — kind `{k}` | {_rate([r for r in shipped if r.get('kind', 'shipped') == k])} |"
          for k in kinds if len(kinds) > 1),
        "",
        (f"Wall time {wall_s / 60:.1f} min with {args.workers} worker process(es) on {platform.machine()} "
        f"({os.cpu_count()} CPUs, load average {load:.1f} at the end); code {code_version()}."),
        "",
        "| task | kind | world | seed | instruction | result | skills run | distance to target (m) | through (share of the path) | robot s | wall s | why not (or the stop's report) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        d = r["goal_distance_m"]
        dist = f"{d:.2f}" if isinstance(d, (int, float)) and math.isfinite(d) else "-"
        why = "; ".join(r["problems"]) or (r["reason"] if r["status"] != "done" else "")
        lines.append(f"| {r['id']} | {r.get('kind', '')} | {r['world']} | {r['seed']} | {_cell(r['instruction'])} | "
                     f"{'ok' if r['success'] else 'FAIL'} | {_cell(' → '.join(r['skills']))} | {dist} | "
                     f"{_cell(_through_cell(r.get('through')))} | "
                     f"{r['robot_time_s']} | {r['wall_s']} | {_cell(why)[:300]} |")
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "agent.md"
    path.write_text("\n".join(lines) + "\n")
    return path
