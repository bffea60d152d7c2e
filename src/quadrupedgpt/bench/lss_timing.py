"""``quadrupedgpt bench lss-timing``: one LSS decision per benchmark terrain, one after another, each
timed alone as ``quadrupedgpt lss --terrain T`` would make it (a fresh process pool per decision, the
same flags and defaults).

Writes ``benchmarks/lss_decision_timing.md`` (wall time, simulated control steps per wall second and
their ratio to raw ``mj_step`` on the same machine, measured in the same run) and every decision as
``benchmarks/lss_decisions/<terrain>.json``. The budget is 60 s per decision on a 2-core machine.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
from pathlib import Path
from typing import Any

from tqdm import tqdm

from quadrupedgpt.adaptation.cache import code_fingerprint
from quadrupedgpt.adaptation.executors import ExecutorConfig
from quadrupedgpt.adaptation.lss import grid_size, planned_jobs, run_lss
from quadrupedgpt.adaptation.lss_cli import (
    add_lss_arguments,
    executor_from_args,
    grow_bar,
    lss_config_from_args,
)
from quadrupedgpt.bench.adaptation import PAPER_TERRAINS, raw_physics_steps_per_s, terrain_list
from quadrupedgpt.outputs import check_output_dir
from quadrupedgpt.reasoning.cli_args import add_reasoner_arguments, reasoner_from_args

BUDGET_S = 60.0


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--terrains", default=",".join(PAPER_TERRAINS), help="comma-separated terrain names")
    p.add_argument("--out-dir", default="out/bench", help="report folder (benchmarks: the checked-in tables)")
    add_reasoner_arguments(p)
    add_lss_arguments(p)


def _load() -> float:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def markdown(rows: list[dict[str, Any]], meta: dict[str, Any]) -> str:
    cfg = meta["config"]
    h = cfg["halving"]
    schedule = f"halving {'-'.join(map(str, h['rungs']))} keeping {h['keep']:g}" if h else "the full grid"
    lines = ["# One LSS decision per terrain, timed alone", "", f"Command: `{meta['command']}`", "",
             (f"Code fingerprint `{meta['code_fingerprint']}`. Each decision as `quadrupedgpt lss --terrain T` "
              f"makes it: {len(cfg['selection_seeds'])} selection seed(s), {schedule}, "
              f"{cfg['edge_rounds']} round(s) of edge search, {meta['workers']} worker processes started "
              "afresh for each decision. Wall time is the whole decision (process start, model compilation, "
              "every episode). 'vs raw physics' divides the control steps per wall second by "
              f"{meta['workers']} cores of bare `mj_step`, measured in the same run: "
              f"{meta['raw_steps_per_s_per_core']:.0f} control steps per second per core. The load average "
              f"is the machine's ({os.cpu_count()} CPUs) just before each decision."), "",
             ("| terrain | candidates | grid steps | edge search: neighbours, steps, adopted | simulated steps "
              "| of the full grid | wall s | steps / wall s | vs raw physics | load avg | winner r_vxy (selection) |"),
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    raw = meta["raw_steps_per_s_per_core"] * meta["workers"]
    for r in rows:
        d = r["decision"]
        edge = "; ".join(f"{e['candidates']}, {e['simulated_steps']}, {'yes' if e['adopted'] else 'no'}"
                         for e in d["edge_search"]) or "none"
        rate = d["simulated_steps"] / d["wall_s"]
        lines.append(f"| {d['terrain']} | {d['n_candidates']} | {d['grid_simulated_steps']} | {edge} "
                     f"| {d['simulated_steps']} | {d['simulated_steps'] / d['full_grid_steps']:.0%} "
                     f"| {d['wall_s']:.1f} | {rate:.0f} | {rate / raw:.3f} | {r['load']:.1f} "
                     f"| {d['metrics']['r_vxy']:.1f} |")
    walls = [r["decision"]["wall_s"] for r in rows]
    verdict = "within" if max(walls) <= BUDGET_S else "**not** within"
    lines += ["", f"Every decision {verdict} {BUDGET_S:.0f} s: {min(walls):.1f}-{max(walls):.1f} s."]
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    check_output_dir(args.out_dir)
    terrains = terrain_list(args.terrains)
    config = lss_config_from_args(args)
    reasoner = reasoner_from_args(args)
    out_dir = Path(args.out_dir)
    (out_dir / "lss_decisions").mkdir(parents=True, exist_ok=True)
    raw = raw_physics_steps_per_s()
    rows = []
    workers = ExecutorConfig(args.executor, args.workers).n_workers
    for t in terrains:
        loc = reasoner.locate_ranges(t.replace("_", " "))
        executor = executor_from_args(args)
        load = _load()
        try:
            total = planned_jobs(grid_size(loc, config), config)
            with tqdm(total=total, desc=f"LSS {t}", file=sys.stderr) as bar:
                d = run_lss(t, reasoner, executor, config, progress=bar.update, location=loc, planned=grow_bar(bar))
        finally:
            executor.close()
        (out_dir / "lss_decisions" / f"{t}.json").write_text(json.dumps(d.to_dict(), indent=2))
        rows.append({"decision": d.to_dict(), "load": load})
    meta = {"command": " ".join(["quadrupedgpt bench lss-timing", *(shlex.quote(a) for a in sys.argv[3:])]),
            "config": config.to_dict(), "workers": workers, "raw_steps_per_s_per_core": raw,
            "code_fingerprint": code_fingerprint()}
    text = markdown(rows, meta)
    print(text)
    (out_dir / "lss_decision_timing.md").write_text(text)
    return 0 if all(r["decision"]["wall_s"] <= BUDGET_S for r in rows) else 1
