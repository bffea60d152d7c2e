"""``quadrupedgpt run``: the main job. An instruction (default: the paper's example) carried out by the
agent on the simulated Go2 in a world (default: ``bed_grass_clothes``), with the offline reasoner or an
LMM endpoint. Writes the video, the trace, the final semantic and cost map PNGs and a summary under
``--out-dir``, and prints the summary.

Every check that can fail (flags, paths, the endpoint, the segmenter's weights) runs before the robot
moves; an earlier run's files in the folder are removed first, so a reused folder never mixes two
runs. Exit codes: 0 done, 1 stopped or refused, 2 a usage or set-up error, 130 interrupted (Ctrl-C:
the summary, the trace's ``run_end`` and the video of what was done are still written).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Iterable
from pathlib import Path

from quadrupedgpt.agent.core import Agent
from quadrupedgpt.agent.navigation import GAITS, NavigationOptions, attach_navigation, save_final_maps
from quadrupedgpt.agent.report import AgentReport
from quadrupedgpt.agent.session import SessionConfig, SimSession, has_display, import_rerun
from quadrupedgpt.agent.trace import Trace
from quadrupedgpt.errors import ConfigError
from quadrupedgpt.locomotion.conditions import add_sensing_arguments, sensing_from_args
from quadrupedgpt.outputs import (
    check_output_dir,
    check_output_file,
    check_seed,
    check_text,
    write_text_atomic,
)
from quadrupedgpt.perception.segmenter import SEGMENTERS, make_segmenter
from quadrupedgpt.reasoning.base import make_reasoner
from quadrupedgpt.reasoning.cli_args import add_reasoner_arguments, config_from_args
from quadrupedgpt.reasoning.client import redact_url
from quadrupedgpt.world.scenarios import WORLDS

#: the files a run writes into its folder (removed at the start of the next run there)
RUN_FILES = ("trace.jsonl", ".trace.jsonl.partial", "summary.txt", "semantic_map.png", "cost_map.png")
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
    add_sensing_arguments(p)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("instruction", nargs="?", default=EXAMPLE, help="what the robot should do "
                   "(default: the paper's example task)")
    add_session_arguments(p, "out/run")


def check_session_arguments(args: argparse.Namespace) -> Path:
    """Every set-up check that can fail before the simulation starts (one line each): seed, output
    folder and files, Rerun, the viewer's display, the reasoner's flags, the segmenter's weights.
    Nothing is written before they pass. Returns the output folder."""
    check_seed(args.seed)
    if args.video:
        check_output_file(args.video, "--video", ".mp4")
    if args.rerun:
        check_output_file(args.rerun, "--rerun", ".rrd")
        import_rerun()
    if args.viewer and not has_display():
        raise ConfigError("--viewer needs a display (DISPLAY or WAYLAND_DISPLAY is not set); "
                          "use --video out.mp4 on a headless machine")
    config_from_args(args)          # ReasonerConfig checks URL, numbers and names
    segmenter = make_segmenter(args.segmenter)
    if hasattr(segmenter, "check"):
        segmenter.check()           # weights and libraries, before anything moves
    return check_output_dir(args.out_dir)


def clear_previous_run(out: Path, video: Path | None) -> None:
    """Remove the files an earlier run left in ``out`` (its trace, summary, maps, speech, default video),
    so that a reused folder never mixes two runs. Other files (the LSS cache) are kept."""
    stale = [out / n for n in RUN_FILES] + [out / "run.mp4"] + ([video] if video is not None else [])
    for path in stale:
        path.unlink(missing_ok=True)
    speech = out / "speech"
    if speech.is_dir():
        for f in speech.iterdir():
            if f.is_file():
                f.unlink()


def open_session(args: argparse.Namespace) -> tuple[SimSession, Agent, Trace, Path]:
    """Reasoner, trace, simulation and agent from the flags, after every up-front check; the reasoner
    is checked with its cheap preflight before anything moves (a down endpoint is a clear
    ReasonerError here)."""
    out = check_session_arguments(args)
    cfg = config_from_args(args)
    reasoner = make_reasoner(cfg)
    video = None if args.no_video else Path(args.video or out / "run.mp4")
    clear_previous_run(out, video)
    sensing = sensing_from_args(args)
    trace = Trace(out / "trace.jsonl", partial=True)
    trace.event("run_start", world=args.world, seed=args.seed, reasoner=cfg.backend,
                model=cfg.model if cfg.backend != "offline" else None,
                base_url=redact_url(cfg.base_url) if cfg.base_url else None, **sensing.describe())
    try:
        session = SimSession(SessionConfig(world=args.world, seed=args.seed, video=video, viewer=args.viewer,
                                           rerun=Path(args.rerun) if args.rerun else None,
                                           speech_dir=out / "speech", sensing=sensing))
        agent = Agent(reasoner, session.runner, trace)
        if session.rr is not None:
            trace.listeners.append(session.on_trace_event)
        agent.preflight()
        options = NavigationOptions(gaits=args.gaits, segmenter=args.segmenter, lss_executor=args.lss_executor,
                                    ray_address=args.ray_address, lss_cache_dir=str(out / "lss-cache"))
        session.navigation = attach_navigation(session.runner, session.world, agent.reasoner, options, trace)
    except BaseException as exc:          # a set-up error (or Ctrl-C) before anything moved: say so
        trace.event("run_end", ok=False, error=f"{type(exc).__name__}: {exc}", files=[])
        trace.close()
        raise
    return session, agent, trace, out


def finish(session: SimSession, trace: Trace, out: Path, reports: list[AgentReport],
           interrupted: bool = False) -> list[Path]:
    """Final maps, summary file and the trace's last event (also after an interruption); returns the
    files written."""
    files = save_final_maps(session.navigation, out, session.world.name)
    for path in files:
        if session.rr is not None:
            import imageio.v2 as imageio

            session.log_image(f"maps/{path.stem}", imageio.imread(path))
    if session.recorder is not None:   # the skills' rows come at their ends, often in the last batch
        session.recorder.flush()
    text = "\n\n".join(r.summary() for r in reports) or "no instruction was carried out"
    if interrupted:
        text += "\n\nthe run was interrupted (Ctrl-C)"
    write_text_atomic(out / "summary.txt", text + "\n")
    trace.event("run_end", ok=not interrupted and all(r.ok for r in reports), interrupted=interrupted,
                files=[str(p) for p in files])
    trace.close()
    return [out / "trace.jsonl", out / "summary.txt", *files]


def execute_all(session: SimSession, agent: Agent, instructions: Iterable[str],
                on_report: Callable[[AgentReport], None] | None = None, hold_s: float = 1.0
                ) -> tuple[list[AgentReport], bool]:
    """Carry out ``instructions`` in the running session; Ctrl-C ends the current one as interrupted
    and stops there (the video, trace and summary of what was done are still written)."""
    reports: list[AgentReport] = []
    with session:
        try:
            for text in instructions:
                reports.append(agent.execute(text))
                if on_report is not None:
                    on_report(reports[-1])
            session.hold(hold_s)
        except KeyboardInterrupt:
            partial = agent.interrupt()
            if partial is not None:
                reports.append(partial)
            return reports, True
    return reports, False


def run(args: argparse.Namespace) -> int:
    check_text(args.instruction, "the instruction")
    session, agent, trace, out = open_session(args)
    reports, interrupted = [], True
    try:
        reports, interrupted = execute_all(session, agent, [args.instruction])
    finally:
        files = finish(session, trace, out, reports, interrupted)
    for report in reports:
        print(report.summary())
    if session.config.video is not None and session.config.video.exists():
        files.insert(0, session.config.video)
    if args.rerun:
        files.append(Path(args.rerun))
    print("wrote: " + ", ".join(str(f) for f in files))
    if interrupted:
        print("interrupted", file=sys.stderr)
        return 130
    return 0 if reports and reports[0].ok else 1
