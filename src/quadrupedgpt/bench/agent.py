"""``quadrupedgpt bench agent``: the whole agent on the simulated Go2. The paper's example task in
``bed_grass_clothes`` over ``--seeds`` world seeds (target: at least 9 of 10 with every subgoal in
order and the robot sitting within 0.5 m of the blue clothes), then the shipped multi-step tasks
(``bench/data/agent_tasks.jsonl``), including a target that does not exist and one that cannot be
reached, which must end with a clear report. Writes ``agent.md`` and ``agent.json`` under ``--out-dir``.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path
from typing import Any

from quadrupedgpt.bench.agent_tasks import AgentTask, bench_world, example_task, judge, load_tasks
from quadrupedgpt.errors import ConfigError
from quadrupedgpt.outputs import check_count, check_output_dir
from quadrupedgpt.robot.processes import simulation_pool


def run_task(task: AgentTask, seed: int, gaits: str = "presets", trace_dir: str | None = None) -> dict[str, Any]:
    """Carry out one task with the offline reasoner in a fresh simulation; the judged result."""
    import tempfile

    from quadrupedgpt.agent import Agent
    from quadrupedgpt.agent.navigation import NavigationOptions, attach_navigation
    from quadrupedgpt.agent.session import SessionConfig, SimSession
    from quadrupedgpt.agent.trace import Trace
    from quadrupedgpt.reasoning import make_reasoner

    world = bench_world(task.world, seed)
    speech = Path(tempfile.mkdtemp(prefix="qgpt-speech-"))   # as `run`: espeak-ng where installed
    session = SimSession(SessionConfig(world=task.world, seed=seed, speech_dir=speech), world=world)
    trace = Trace(Path(trace_dir) / f"{task.id}_seed{seed}.jsonl" if trace_dir else None)
    agent = Agent(make_reasoner(), session.runner, trace)
    attach_navigation(session.runner, world, agent.reasoner, NavigationOptions(gaits=gaits), trace)
    t0 = time.perf_counter()
    try:
        report = agent.execute(task.instruction)
    except Exception as exc:
        trace.close()
        return _crashed(task, seed, exc, session.sim.time_s, time.perf_counter() - t0)
    wall = time.perf_counter() - t0
    trace.close()
    posture = session.runner.posture()
    xy = session.sim.state().base_pos[:2]
    ok, problems = judge(task, report, world, xy, posture.value if posture else None)
    nav = [s.result.data for s in report.steps if s.call.name == "navigate_to"]
    return {"id": task.id, "kind": task.kind, "world": task.world, "seed": seed, "instruction": task.instruction, "success": ok,
            "problems": problems, "status": report.status, "reason": report.reason,
            "skills": [f"{s.call.name}{'' if s.result.ok else '(failed)'}" for s in report.steps],
            "replans": report.replans, "recoveries": report.recoveries,
            "robot_time_s": round(session.sim.time_s, 1), "wall_s": round(wall, 1),
            "goal_distance_m": _finite(nav[-1].get("goal_distance_m")) if nav else None,
            "falls": sum(int(d.get("falls", 0)) for d in nav), "through": _through(nav)}


def _through(nav: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Ground truth per ``through`` category over all navigate_to runs: whether the walked path entered
    and exited it in one of them, and the largest share of a path on it."""
    out: dict[str, dict[str, Any]] = {}
    for d in nav:
        for cat, t in (d.get("through_truth") or {}).items():
            o = out.setdefault(cat, {"crossed": False, "share": 0.0})
            o["crossed"] = o["crossed"] or bool(t.get("entered") and t.get("exited"))
            o["share"] = max(o["share"], float(t.get("share", 0.0)))
    return out


def _crashed(task: AgentTask, seed: int, exc: Exception, robot_s: float, wall_s: float) -> dict[str, Any]:
    import traceback

    where = traceback.extract_tb(exc.__traceback__)[-1]
    why = f"crashed: {type(exc).__name__}: {exc} (at {Path(where.filename).name}:{where.lineno})"
    return {"id": task.id, "world": task.world, "seed": seed, "instruction": task.instruction, "success": False,
            "problems": [why], "status": "crashed", "reason": why, "skills": [], "replans": 0, "recoveries": 0,
            "robot_time_s": round(robot_s, 1), "wall_s": round(wall_s, 1), "goal_distance_m": None, "falls": 0,
            "through": {}}


def _finite(x: Any) -> float | None:
    return float(x) if isinstance(x, (int, float)) and math.isfinite(x) else None


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seeds", type=int, default=10, help="seeds of the example world (default 10)")
    p.add_argument("--tasks", default=None, metavar="JSONL", help="task file (default: the shipped set)")
    p.add_argument("--only", nargs="*", default=None, metavar="ID", help="run only these task ids "
                   "('example' for the example task)")
    p.add_argument("--workers", type=int, default=2, help="parallel processes (default 2)")
    p.add_argument("--gaits", default="presets", choices=["presets", "lss"], help="gait source while walking")
    p.add_argument("--out-dir", default="out/bench", help="where agent.md and agent.json go (benchmarks: the checked-in ones)")
    p.add_argument("--trace-dir", default=None, metavar="DIR", help="also keep each episode's trace here")


def _jobs(args: argparse.Namespace) -> list[tuple[AgentTask, int]]:
    jobs = [(example_task(), s) for s in range(args.seeds)]
    jobs += [(t, t.seed) for t in load_tasks(args.tasks)]
    if args.only is not None:
        known = sorted({t.id for t, _ in jobs})
        unknown = sorted(set(args.only) - set(known))
        if unknown or not args.only:
            raise ConfigError(f"--only: unknown task id(s) {unknown or '(none given)'}; known: {', '.join(known)}")
        jobs = [j for j in jobs if j[0].id in args.only]
    return jobs


def run(args: argparse.Namespace) -> int:
    from quadrupedgpt.bench.agent_report import write_report

    check_count(args.seeds, "--seeds", 0, 1000)
    check_count(args.workers, "--workers", 1, 64)
    check_output_dir(args.out_dir)
    if args.trace_dir:
        check_output_dir(args.trace_dir, "--trace-dir")
    jobs = _jobs(args)
    if not jobs:
        raise ConfigError("no task to run: --seeds 0 and no shipped task selected")
    t0 = time.perf_counter()
    rows: list[dict[str, Any]] = []
    with simulation_pool(args.workers) as pool:
        futures = [pool.submit(run_task, task, seed, args.gaits, args.trace_dir) for task, seed in jobs]
        for fut in futures:
            row = fut.result()
            rows.append(row)
            mark = "ok  " if row["success"] else "FAIL"
            print(f"{mark} {row['id']:8s} seed {row['seed']:2d}  {row['wall_s']:6.1f} s  "
                  f"{'; '.join(row['problems'])[:150]}", flush=True)
    out = Path(args.out_dir)
    md = write_report(rows, out, time.perf_counter() - t0, args)
    (out / "agent.json").write_text(json.dumps(rows, indent=1) + "\n")
    print(f"wrote {md} and {out / 'agent.json'}")
    return 0
