"""Markdown tables and the ablation bar plot of ``bench adaptation`` (layout of the paper's tables)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from quadrupedgpt.adaptation.methods import ABLATION_METHODS, LABELS, TABLE_METHODS

METRICS = ("r_vxy", "r_wz", "r_cf", "r_cv")   # the paper's column order
Result = dict[str, Any]


def _row(res: Result, name: str) -> dict[str, Any] | None:
    return res["methods"].get(name)


def _vxy(res: Result, name: str) -> float:
    row = _row(res, name)
    return float("nan") if row is None else row["metrics"]["r_vxy"]


def _method_table(results: list[Result]) -> list[str]:
    lines = ["| terrain | method | r_vxy | r_wz | r_cf | r_cv | falls |", "|---|---|---|---|---|---|---|"]
    for res in results:
        rnd = _row(res, "random")
        for name in TABLE_METHODS:
            row = _row(res, name)
            if row is None:
                why = res["errors"].get(name, "")[:60]
                lines.append(f"| {res['terrain']} | {LABELS[name]} | n/a: {why} | | | | |")
                continue
            cells = []
            for m in METRICS:
                cell = f"{row['metrics'][m]:.2f}"
                if name == "auto_lss" and rnd is not None:
                    cell = f"**{cell} ({row['metrics'][m] - rnd['metrics'][m]:+.2f})**"
                cells.append(cell)
            lines.append(f"| {res['terrain']} | {LABELS[name]} | " + " | ".join(cells)
                         + f" | {row['falls']}/{row['episodes']} |")
    return lines


def _checks(results: list[Result]) -> list[str]:
    lines = [("| terrain | LSS ≥ Auto | LSS ≥ Fixed | LSS ≥ Random | halving within 2 points of the full grid "
              "| halving steps ≤ 1/3 of the full grid's |"), "|---|---|---|---|---|---|"]
    for res in results:
        lss = _vxy(res, "auto_lss")
        marks = [("yes" if lss >= _vxy(res, m) else "**no**") + f" ({lss - _vxy(res, m):+.2f})"
                 for m in ("auto", "fixed", "random")]
        d = res["decisions"]
        if "full_grid" in d:
            h = d["halving"]      # its grid stage: edge search comes after, on candidates the grid lacks
            gap = d["full_grid"]["metrics"]["r_vxy"] - (h.get("grid_metrics") or h["metrics"])["r_vxy"]
            frac = (h.get("grid_simulated_steps") or h["simulated_steps"]) / max(1, d["full_grid"]["simulated_steps"])
            marks += [("yes" if gap <= 2.0 else "**no**") + f" ({gap:.2f} below)",
                      ("yes" if frac <= 1 / 3 else "**no**") + f" ({frac:.0%})"]
        else:
            marks += ["not run", "not run"]
        lines.append(f"| {res['terrain']} | " + " | ".join(marks) + " |")
    return lines


def _speed(results: list[Result], raw: float, workers: int) -> list[str]:
    lines = [("| terrain | candidates | search | simulated steps | of N full episodes | wall s | steps / wall s "
              "| vs raw physics | load avg | winner r_vxy (selection) | winner r_vxy (evaluation) |"),
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for res in results:
        for key, label, method in (("halving", "halving", "auto_lss"), ("full_grid", "full grid", "full_grid_lss")):
            d = res["decisions"].get(key)
            if d is None:
                continue
            rate = d["simulated_steps"] / d["wall_s"]
            lines.append(f"| {res['terrain']} | {d['n_candidates']} | {label} | {d['simulated_steps']} "
                         f"| {d['simulated_steps'] / d['full_grid_steps']:.0%} | {d['wall_s']:.1f} | {rate:.0f} "
                         f"| {rate / (raw * workers):.3f} | {res.get('load', {}).get(key, float('nan')):.1f} "
                         f"| {d['metrics']['r_vxy']:.2f} | {_vxy(res, method):.2f} |")
    return lines


def _sweep(results: list[Result]) -> list[str]:
    rows = [r for r in results if r.get("sweep")]
    if not rows:
        return []
    schedules = [(tuple(s["rungs"]), s["keep"]) for s in rows[0]["sweep"]]
    lines = ["", ("Halving schedules priced on each full grid (r_vxy below the full grid's winner / steps as a "
                  "share of the full grid's; early rungs as configured: their seeds and the step their r_vxy "
                  "counts from):"), "",
             "| rungs, keep | " + " | ".join(r["terrain"] for r in rows) + " |",
             "|---|" + "---|" * len(rows)]
    for k, (rungs, keep) in enumerate(schedules):
        cells = [f"{r['sweep'][k]['gap']:.2f} / {r['sweep'][k]['fraction']:.0%}" for r in rows]
        lines.append(f"| {'-'.join(map(str, rungs))}, {keep:g} | " + " | ".join(cells) + " |")
    budgets = list(rows[0]["rank_correlation"])
    lines += ["", "Rank correlation (Spearman) between r_vxy after b steps and after the whole episode:", "",
              "| terrain | " + " | ".join(f"b = {b}" for b in budgets) + " |", "|---|" + "---|" * len(budgets)]
    for r in rows:
        lines.append(f"| {r['terrain']} | " + " | ".join(f"{r['rank_correlation'][b]:+.2f}" for b in budgets) + " |")
    return lines


def _params(results: list[Result]) -> list[str]:
    lines = []
    for res in results:
        d = res["decisions"]["halving"]
        levels = ", ".join(f"{k} {v}" + (" (fell back)" if k in d["fallback"] else "") for k, v in d["levels"].items())
        lines.append(f"- **{res['terrain']}** (the reasoner read {res['description']!r}): located {levels}; "
                     f"gait {d['gait']}")
        for name in ("auto_lss", "auto_lss_grid", "full_grid_lss", "auto", "expert", "determining", "determining_range"):
            row = _row(res, name)
            if row is not None:
                lines.append(f"  - {LABELS.get(name, 'LSS (full grid)')}: `{row['params'][0]}`")
    return lines


def markdown(results: list[Result], meta: dict[str, Any], plot_name: str) -> str:
    cfg, halving = meta["config"], meta["config"]["halving"]
    sel = "; ".join(f"{r['terrain']} {', '.join(map(str, r.get('selection_seeds', cfg['selection_seeds'])))}"
                    for r in results)
    ev = results[0]["eval_seeds"] if results else [0]
    schedule = (f"rungs {'-'.join(map(str, halving['rungs']))} steps, keep {halving['keep']:g}"
                + (f", early rungs on {halving['early_seeds']} seed(s)" if halving.get('early_seeds') else "")
                + (f" scored from step {halving['early_from_step']}" if halving.get('early_from_step') else "")
                if halving else "off")
    lines = [f"# Adaptation benchmark ({meta['backend']} reasoner)", "", f"Command: `{meta['command']}`", "",
             (f"Code fingerprint (locomotion, robot, terrain, adaptation sources): "
              f"`{meta.get('code_fingerprint', '?')}`."), "",
             (f"Percent of the maximum episodic reward over {cfg['control_steps']} control steps at 50 Hz, "
              f"v_x = 1.0 m/s, mean over evaluation seeds {ev[0]}..{ev[-1]} ({meta['eval_seeds']} episodes per "
              f"parameter set), which selection never saw (selection seeds: {sel})."), "",
             (f"**Random** is {meta['random_sets']} parameter sets drawn uniformly from the full range table "
              "(trot), averaged: it stands in for the paper's ten human tuners (\"Manual\"); no people tuned "
              "anything here. **Fixed**: every parameter at the middle of its full range. **Expert**: the "
              f"shipped hand-tuned preset. **Auto+LSS**: successive halving ({schedule})"
              + (f", then up to {cfg['edge_rounds']} round(s) of edge search one sampling interval past a "
                 "located range whose edge the winner sits on"
                 + (f" (the same schedule, keeping {cfg['edge_keep']:.2g} of the neighbours past the early rung)"
                    if cfg.get("edge_keep") else "") if cfg.get("edge_rounds") else "")
              + "; in parentheses its gain over Random. **Auto+LSS, located ranges only**: the same decision's "
              "winner before edge search (the paper's LSS)."), ""]
    if meta["backend"] == "offline":
        lines += [("The offline reasoner's numbers are the midpoints of the levels it locates, so its Auto "
                   "and Auto+prior coincide and its Determining answers are those midpoints too: with this "
                   "backend the ablation separates simulating from not simulating, not model judgement."), ""]
    lines += ["## Methods", ""] + _method_table(results)
    lines += ["", "## Checks (r_vxy: evaluation seeds; halving: selection seeds)", ""] + _checks(results)
    lines += ["", "## Successive halving against the full grid; LSS speed", "",
              (f"{meta['workers']} worker processes. Raw physics (bare `mj_step` on one core, as in `bench "
               f"speed`): {meta['raw_steps_per_s_per_core']:.0f} control steps per second; 'vs raw physics' "
               "divides the LSS rate by that times the workers. Wall times include process start-up, model "
               "compilation and the MPC controller, on a machine shared with other jobs. 'of N full episodes' "
               "is the share of every candidate simulated for the whole episode (falls end episodes early). "
               "'load avg' "
               "is the machine's 1-minute load average when the search started (2 CPUs: above 2 means "
               "other jobs were competing).")]
    lines += [""] + _speed(results, meta["raw_steps_per_s_per_core"], meta["workers"]) + _sweep(results)
    lines += ["", "## Ablation: Sampling (LSS) vs Determining", "", f"![ablation]({plot_name})", "",
              "| terrain | Sampling (LSS) | Determining | Determining (selected range) |", "|---|---|---|---|"]
    for res in results:
        cells = " | ".join(f"{_vxy(res, v):.2f}" for v in ABLATION_METHODS.values())
        lines.append(f"| {res['terrain']} | {cells} |")
    lines += ["", "## Parameters", ""] + _params(results)
    return "\n".join(lines) + "\n"


def ablation_plot(results: list[Result], path: Path) -> None:
    """Grouped bars: r_vxy of Sampling / Determining / Determining (selected range) per terrain."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    labels = ["Sampling (LSS)", "Determining", "Determining (selected range)"]
    x = np.arange(len(results))
    fig, ax = plt.subplots(figsize=(max(6.0, 1.6 * len(results) + 2), 4))
    for k, (name, label) in enumerate(zip(ABLATION_METHODS.values(), labels)):
        bars = ax.bar(x + (k - 1) * 0.27, [_vxy(r, name) for r in results], 0.27, label=label)
        ax.bar_label(bars, fmt="%.0f", fontsize=7)
    ax.set_xticks(x, [r["terrain"].replace("_", "\n") for r in results])
    ax.set_ylabel("r_vxy (% of max), evaluation seeds")
    ax.set_ylim(0, 118)
    ax.set_title("LSS ablation: simulated selection vs the reasoner's pick", fontsize=10)
    ax.legend(fontsize=8, loc="upper center", ncol=3, frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
