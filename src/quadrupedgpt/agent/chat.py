"""``quadrupedgpt chat``: an interactive prompt; each line is an instruction carried out in the one
running simulation (the robot stays where the last instruction left it). ``quit``, ``exit`` or the end
of input ends the session; the video, trace and maps cover the whole session. A line that is not
valid text (undecodable bytes) is refused with one line and the session goes on; Ctrl-C ends it with
everything done so far written (exit 130)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator

from quadrupedgpt.agent.cli import add_session_arguments, execute_all, finish, open_session
from quadrupedgpt.agent.report import AgentReport
from quadrupedgpt.errors import ConfigError
from quadrupedgpt.outputs import check_text

QUIT = {"quit", "exit", "q", ":q"}


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_session_arguments(p, "out/chat")


def instructions(interactive: bool) -> Iterator[str]:
    """The instructions typed on stdin until quit or end of input (blank and # lines skipped)."""
    while True:
        if interactive:
            print("> ", end="", flush=True)
        try:
            line = sys.stdin.readline()
        except UnicodeDecodeError:
            print("error: that line is not valid UTF-8 text; skipped", file=sys.stderr, flush=True)
            continue
        if not line:
            return
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        if text.lower() in QUIT:
            return
        try:
            yield check_text(text, "the instruction")
        except ConfigError as exc:
            print(f"error: {exc}; skipped", file=sys.stderr, flush=True)


def run(args: argparse.Namespace) -> int:
    session, agent, trace, out = open_session(args)
    print(f"QuadrupedGPT chat in '{args.world}' ({agent.reasoner.name} reasoner). "
          "Type an instruction; 'quit' ends.", flush=True)
    reports: list[AgentReport] = []
    interrupted = True
    try:
        reports, interrupted = execute_all(session, agent, instructions(sys.stdin.isatty()),
                                           on_report=lambda r: print(r.summary(), flush=True), hold_s=0.5)
    finally:
        files = finish(session, trace, out, reports, interrupted)
    if session.config.video is not None and session.config.video.exists():
        files.insert(0, session.config.video)
    done = sum(r.ok for r in reports)
    print(f"{done}/{len(reports)} instruction(s) done; wrote: " + ", ".join(str(f) for f in files))
    if interrupted:
        print("interrupted", file=sys.stderr)
        return 130
    return 0 if done == len(reports) else 1
