"""The one command-line entry point: ``quadrupedgpt <command> ...``.

Exit codes, for every command: 0 done, 1 stopped or refused (a fall, a failed plan, a refusal),
2 a usage or set-up error (one line ``error: ...`` on stderr, nothing else), 130 interrupted (Ctrl-C).

Each command lives in its own module that exposes ``add_arguments(parser)`` and ``run(args) -> int``.
The registries below map a command name to that module; modules are imported only when their command
runs, so ``quadrupedgpt --help`` stays fast and a missing optional dependency only affects its command.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys

from quadrupedgpt.errors import QuadrupedGPTError

# name -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "walk": ("quadrupedgpt.locomotion.walk_cli", "walk the simulated Go2 on a terrain (optionally write a video)"),
    "run": ("quadrupedgpt.agent.cli", "the main job: an instruction carried out by the agent in simulation "
            "(default: the paper's example)"),
    "chat": ("quadrupedgpt.agent.chat", "interactive: each line an instruction carried out in the running simulation"),
    "plan": ("quadrupedgpt.reasoning.plan_cli", "decompose an instruction into skills (offline or an LMM)"),
    "lss": ("quadrupedgpt.adaptation.lss_cli", "Location-Simulation-Selection: behaviour parameters for a terrain"),
    "sim-bridge": ("quadrupedgpt.sim_bridge.cli", ("the simulated Go2 serving the real robot's DDS topics "
                                                   "(rt/lowstate, rt/sportmodestate, the sport service, rt/lowcmd)")),
}

# quadrupedgpt bench <name>
BENCHMARKS: dict[str, tuple[str, str]] = {
    "locomotion": ("quadrupedgpt.bench.locomotion", "the four locomotion metrics on the benchmark terrains"),
    "speed": ("quadrupedgpt.bench.speed", "simulation + controller speed against raw mj_step and real time"),
    "planning": ("quadrupedgpt.bench.planning", "fast-marching path cost/length vs optimum, time per plan and map update"),
    "instructions": ("quadrupedgpt.bench.instructions", "instruction decomposition against the gold set"),
    "mapping": ("quadrupedgpt.bench.mapping", "2D instance map vs ground truth on generated worlds (IoU, counts, centroids)"),
    "adaptation": ("quadrupedgpt.bench.adaptation", "LSS vs Fixed/Random/Expert/Auto on the terrains, ablation, halving, speed"),
    "agent": ("quadrupedgpt.bench.agent", "the whole agent: the paper's example over seeds and the shipped multi-step tasks"),
    "lss-timing": ("quadrupedgpt.bench.lss_timing", "one LSS decision per terrain, timed alone (the 60 s budget)"),
    "navigation": ("quadrupedgpt.bench.navigation", "navigate_to closed loop on seeded worlds: cost map vs no cost"),
    "model": ("quadrupedgpt.bench.model", "the own Go2 model against the official one: each deviation undone, measured"),
    "terrains": ("quadrupedgpt.bench.terrains", "the Go2 on terrains drawn over the range it must walk (no-fall rate)"),
}


def _add_module_parser(sub: argparse._SubParsersAction, name: str, module: str, help_: str) -> None:
    p = sub.add_parser(name, help=help_, description=help_)
    mod = importlib.import_module(module)
    mod.add_arguments(p)
    p.set_defaults(_run=mod.run)


def build_parser(argv: list[str]) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="quadrupedgpt", description=__doc__.splitlines()[0])
    parser.add_argument("-v", "--verbose", action="store_true", help="debug logging")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    # Import only the module of the command being run (help lists every command).
    wanted = next((a for a in argv if not a.startswith("-")), None)
    for name, (module, help_) in COMMANDS.items():
        if name == wanted:
            _add_module_parser(sub, name, module, help_)
        else:
            sub.add_parser(name, help=help_)
    bench = sub.add_parser("bench", help="run a benchmark and write its results under benchmarks/")
    bench_sub = bench.add_subparsers(dest="benchmark", metavar="BENCHMARK")
    wanted_bench = None
    if wanted == "bench":
        rest = argv[argv.index("bench") + 1:]
        wanted_bench = next((a for a in rest if not a.startswith("-")), None)
    for name, (module, help_) in BENCHMARKS.items():
        if name == wanted_bench:
            _add_module_parser(bench_sub, name, module, help_)
        else:
            bench_sub.add_parser(name, help=help_)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO,
                        format="%(levelname)s %(name)s: %(message)s")
    run = getattr(args, "_run", None)
    if run is None:
        parser.print_help()
        return 2
    try:
        return int(run(args) or 0)
    except QuadrupedGPTError as exc:
        print(f"error: {one_line(str(exc))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


def one_line(message: str) -> str:
    """A message on one line (continuation lines joined with spaces), valid text whatever it holds."""
    text = " ".join(part.strip() for part in message.splitlines() if part.strip())
    return text.encode("utf-8", "replace").decode("utf-8")


if __name__ == "__main__":
    sys.exit(main())
