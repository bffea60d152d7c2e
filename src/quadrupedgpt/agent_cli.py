"""``quadrupedgpt run``: the main job. An instruction (default: the paper's example) carried out by the
agent on the simulated Go2 in a world (default: ``bed_grass_clothes``), with the offline reasoner or an
LMM endpoint. Writes the video, the trace, the final semantic and cost map PNGs and a summary under
``--out-dir``, and prints the summary.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from quadrupedgpt.agent import Agent
from quadrupedgpt.agent_navigation import GAITS, NavigationOptions, attach_navigation, save_final_maps
from quadrupedgpt.agent_report import AgentReport
from quadrupedgpt.agent_session import SessionConfig, SimSession
from quadrupedgpt.agent_trace import Trace
from quadrupedgpt.perception.segmenter import SEGMENTERS
from quadrupedgpt.reasoning.base import make_reasoner
from quadrupedgpt.reasoning.cli_args import add_reasoner_arguments, config_from_args
from quadrupedgpt.world.scenarios import WORLDS

EXAMPLE = ("squat down, stand up, greet me, then walk through the bed and grass, find the blue clothes, "
           "and sit next to them")


def add_session_arguments(p: argparse.ArgumentParser, default_out: str) -> None:
    """World, recording and reasoner flags shared by ``run`` and ``chat``."""
    p.add_argument("--world", default="bed_grass_clothes", choices=sorted(WORLDS), help="simulated world")
    p.add_argument("--seed", type=int, default=0, help="world seed (layout jitter of the generated parts)")
    p.add_argument("--out-dir", default=default_out, metavar="DIR",
                   help=f"where the trace, maps, speech and summary go (default {default_out})")
    p.add_argument("--video", default=None, metavar="OUT.mp4", help="MP4 to write (default DIR/run.mp4)")
    p.add_argument("--no-video", action="store_true", help="write no video (faster)")
    p.add_argument("--viewer", action="store_true", help="watch live in mujoco.viewer (needs a display)")
    p.add_argument("--rerun", default=None, metavar="OUT.rrd", help="also write a Rerun recording (rerun-sdk)")
    p.add_argument("--gaits", default="presets", choices=GAITS,
                   help="behaviour parameters per terrain while walking: the expert presets (default) or "
                        "LSS (one search per terrain kind met, minutes each, cached in DIR/lss-cache)")
    p.add_argument("--lss-executor", default="local", choices=["local", "ray"],
                   help="where LSS simulates its candidates (ray: a Ray cluster, see --ray-address)")
    p.add_argument("--ray-address", default=None, metavar="ADDR", help="Ray cluster, e.g. auto or ray://head:10001")
    p.add_argument("--segmenter", default="oracle", choices=sorted(SEGMENTERS),
                   help="open-vocabulary masks: the simulation oracle or CLIPSeg (local weights)")
    add_reasoner_arguments(p)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("instruction", nargs="?", default=EXAMPLE, help="what the robot should do "
                   "(default: the paper's example task)")
    add_session_arguments(p, "out/run")


def open_session(args: argparse.Namespace) -> tuple[SimSession, Agent, Trace, Path]:
    """Reasoner, trace, simulation and agent from the flags; the reasoner is checked with one cheap
    question before anything moves (a down endpoint is a clear ReasonerError here)."""
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cfg = config_from_args(args)
    reasoner = make_reasoner(cfg)
    trace = Trace(out / "trace.jsonl")
    trace.event("run_start", world=args.world, seed=args.seed, reasoner=cfg.backend,
                model=cfg.model if cfg.backend != "offline" else None, base_url=cfg.base_url)
    video = None if args.no_video else Path(args.video or out / "run.mp4")
    session = SimSession(SessionConfig(world=args.world, seed=args.seed, video=video, viewer=args.viewer,
                                       rerun=Path(args.rerun) if args.rerun else None,
                                       speech_dir=out / "speech"))
    agent = Agent(reasoner, session.runner, trace)
    agent.preflight()
    options = NavigationOptions(gaits=args.gaits, segmenter=args.segmenter, lss_executor=args.lss_executor,
                                ray_address=args.ray_address, lss_cache_dir=str(out / "lss-cache"))
    session.navigation = attach_navigation(session.runner, session.world, agent.reasoner, options)
    return session, agent, trace, out


def finish(session: SimSession, trace: Trace, out: Path, reports: list[AgentReport]) -> list[Path]:
    """Final maps, summary file and the trace's last event; returns the files written."""
    files = save_final_maps(session.navigation, out)
    for path in files:
        if session.rr is not None:
            import imageio.v2 as imageio

            session.log_image(f"maps/{path.stem}", imageio.imread(path))
    text = "\n\n".join(r.summary() for r in reports)
    (out / "summary.txt").write_text(text + "\n", encoding="utf-8")
    trace.event("run_end", ok=all(r.ok for r in reports), files=[str(p) for p in files])
    trace.close()
    return [out / "trace.jsonl", out / "summary.txt", *files]


def run(args: argparse.Namespace) -> int:
    session, agent, trace, out = open_session(args)
    with session:
        report = agent.execute(args.instruction)
        session.hold(1.0)
    files = finish(session, trace, out, [report])
    print(report.summary())
    if session.config.video is not None:
        files.insert(0, session.config.video)
    if args.rerun:
        files.append(Path(args.rerun))
    print("wrote: " + ", ".join(str(f) for f in files))
    return 0 if report.ok else 1
