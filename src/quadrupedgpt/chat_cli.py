"""``quadrupedgpt chat``: an interactive prompt; each line is an instruction carried out in the one
running simulation (the robot stays where the last instruction left it). ``quit``, ``exit`` or the end
of input ends the session; the video, trace and maps cover the whole session."""

from __future__ import annotations

import argparse
import sys

from quadrupedgpt.agent_cli import add_session_arguments, finish, open_session
from quadrupedgpt.agent_report import AgentReport

QUIT = {"quit", "exit", "q", ":q"}


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_session_arguments(p, "out/chat")


def run(args: argparse.Namespace) -> int:
    session, agent, trace, out = open_session(args)
    interactive = sys.stdin.isatty()
    reports: list[AgentReport] = []
    print(f"QuadrupedGPT chat in '{args.world}' ({agent.reasoner.name} reasoner). "
          "Type an instruction; 'quit' ends.", flush=True)
    with session:
        while True:
            if interactive:
                print("> ", end="", flush=True)
            line = sys.stdin.readline()
            if not line:
                break
            text = line.strip()
            if not text or text.startswith("#"):
                continue
            if text.lower() in QUIT:
                break
            report = agent.execute(text)
            reports.append(report)
            print(report.summary(), flush=True)
        session.hold(0.5)
    files = finish(session, trace, out, reports)
    if session.config.video is not None:
        files.insert(0, session.config.video)
    done = sum(r.ok for r in reports)
    print(f"{done}/{len(reports)} instruction(s) done; wrote: " + ", ".join(str(f) for f in files))
    return 0 if done == len(reports) else 1
