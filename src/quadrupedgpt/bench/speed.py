"""``quadrupedgpt bench speed``: simulation + controller against raw ``mj_step`` and real time.

In one process and one run: (1) raw ``mj_step`` of the same model with zero torques, (2) the full loop
(state read-out, MPC controller, torques, ``mj_step``) trotting at 1 m/s on flat ground. Reports
simulated seconds per wall second (the real-time factor) of both and their ratio.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import mujoco

from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.locomotion.episode import make_sim
from quadrupedgpt.locomotion.mpc_controller import MPCController
from quadrupedgpt.outputs import check_number, check_output_dir
from quadrupedgpt.terrain import get_terrain


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per measurement")
    p.add_argument("--out-dir", default="out/bench", help="report folder (benchmarks: the checked-in tables)")


def measure(seconds: float) -> dict[str, float]:
    params = BehaviorParams()
    terrain = get_terrain("flat")
    n = int(seconds / 0.005)
    sim = make_sim(terrain, 0, params)
    t0 = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(sim.model, sim.data)
    raw = time.perf_counter() - t0
    sim = make_sim(terrain, 0, params)
    ctrl = MPCController()
    ctrl.reset(sim.state(), params)
    cmd = VelocityCommand(vx=1.0)
    t0 = time.perf_counter()
    for _ in range(n):
        sim.apply_command(ctrl.compute(sim.state(), cmd, params))
        sim.step()
    full = time.perf_counter() - t0
    sim_s = n * 0.005
    return {"sim_seconds": sim_s, "raw_rtf": sim_s / raw, "full_rtf": sim_s / full, "ratio": raw / full}


def _pin_to_one_core() -> str:
    """Pin this process (and its BLAS threads) to one core, as the target is stated for one core."""
    if hasattr(os, "sched_setaffinity"):
        core = min(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {core})
        return f"pinned to core {core}"
    return "not pinned (no sched_setaffinity here)"


def run(args: argparse.Namespace) -> int:
    check_number(args.seconds, "--seconds", 0.1, 600)
    check_output_dir(args.out_dir)
    pinned = _pin_to_one_core()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    r = measure(args.seconds)
    text = (f"# Speed: simulation + controller\n\nCommand: `quadrupedgpt bench speed --seconds {args.seconds:g}`\n\n"
            f"One core ({pinned}, niceness {os.nice(0)}; 1-minute load average {load:.1f} on {os.cpu_count()} CPUs "
            f"at the start), "
            f"trot at 1 m/s on flat ground, physics at 200 Hz, MPC at 50 Hz. Both loops run in the same "
            f"process one after the other, so their ratio is robust to a busy machine; the real-time factors "
            f"are not.\n\n"
            f"| loop | real-time factor |\n|---|---|\n"
            f"| raw mj_step | {r['raw_rtf']:.1f}x |\n| state + MPC controller + mj_step | {r['full_rtf']:.1f}x |\n\n"
            f"Full loop / raw physics speed: {r['ratio']:.3f}\n")
    print(text)
    Path(args.out_dir).mkdir(parents=True, exist_ok=True)
    (Path(args.out_dir) / "speed.md").write_text(text)
    return 0 if r["full_rtf"] >= 10 else 1
