"""``quadrupedgpt sim-bridge``: the simulated Go2 on the robot's DDS topics, for the real-robot path.

    quadrupedgpt sim-bridge --world bed_grass_clothes              # loopback, until Ctrl-C
    quadrupedgpt sim-bridge --world frontier_wall --seconds 30 --iface lo

Prints one JSON line of counters when it stops (messages sent, rates achieved, requests, low-level
commands accepted and dropped for a bad CRC, overruns).
"""

from __future__ import annotations

import argparse
import json
import logging

from quadrupedgpt.outputs import check_count, check_number, check_seed
from quadrupedgpt.world.scenarios import WORLDS

log = logging.getLogger(__name__)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--world", default="bed_grass_clothes", choices=sorted(WORLDS), help="the world to stand in")
    p.add_argument("--iface", default="lo", help="network interface for DDS (lo: this computer only)")
    p.add_argument("--seed", type=int, default=0, help="the world's seed")
    p.add_argument("--seconds", type=float, default=None, help="stop after this much wall time (default: Ctrl-C)")
    p.add_argument("--domain", type=int, default=0, help="DDS domain id")


def run(args: argparse.Namespace) -> int:
    from quadrupedgpt.sim_bridge.server import SimBridge

    check_seed(args.seed)
    check_count(args.domain, "--domain", 0, 232)
    if args.seconds is not None:
        check_number(args.seconds, "--seconds", 0.0, 86400.0, low_open=True)

    bridge = SimBridge(args.world, seed=args.seed, interface=args.iface, domain_id=args.domain)
    log.info("sim-bridge: %s (seed %d) on %s, domain %d", args.world, args.seed, args.iface, args.domain)
    print("ready", flush=True)
    stats = bridge.serve(args.seconds)
    print(json.dumps(stats), flush=True)
    return 0
