"""First contact with a real Go2: read its state, then (after a confirmation) run skills.

    python -m quadrupedgpt.skills.real_cli --iface eth0                      # state only, nothing moves
    python -m quadrupedgpt.skills.real_cli --iface eth0 sit_down stand_up    # asks before moving

Prints the sport-mode state (body height, attitude, measured posture) for ``--seconds``, then runs each
named skill with :class:`RealSkillRunner` and prints its result as JSON. The robot is damped on exit,
on Ctrl-C and on any error. Exit codes: 0 all skills succeeded, 1 a skill failed, 2 no robot/SDK.
``--backend`` picks the link (:data:`~quadrupedgpt.robot.go2_real.BACKENDS`; default ``dds``, no SDK needed).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable, Sequence

from quadrupedgpt.errors import QuadrupedGPTError
from quadrupedgpt.robot.go2_real import BACKENDS, Go2RealConfig, RealGo2
from quadrupedgpt.skills.real_runner import REAL_SKILLS, RealSkillRunner
from quadrupedgpt.skills.speech import default_speaker


def parse(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m quadrupedgpt.skills.real_cli", description=__doc__.splitlines()[0])
    p.add_argument("skills", nargs="*", metavar="SKILL",
                   help=f"skills to run in order: {', '.join(sorted(REAL_SKILLS))}")
    p.add_argument("--iface", default=None, help="network interface wired to the robot (e.g. eth0; lo for "
                   "quadrupedgpt sim-bridge on this computer)")
    p.add_argument("--backend", default="dds", choices=sorted(BACKENDS),
                   help="dds: the project's own DDS types (cyclonedds); unitree_sdk2py: Unitree's SDK")
    p.add_argument("--seconds", type=float, default=1.0, help="how long to print the state first")
    p.add_argument("--say", default="Hello, I am QuadrupedGPT.", help="text for the speaking skill")
    p.add_argument("--speech-dir", default="out/speech", help="where speaking writes WAV files")
    p.add_argument("--yes", action="store_true", help="do not ask before moving the robot")
    args = p.parse_args(argv)
    unknown = [s for s in args.skills if s not in REAL_SKILLS]
    if unknown:
        p.error(f"unknown skill(s) {unknown}; allowed: {', '.join(sorted(REAL_SKILLS))}")
    return args


def main(argv: Sequence[str] | None = None, connect: Callable[[Go2RealConfig], RealGo2] = RealGo2.connect,
         ask: Callable[[str], str] = input, sleep: Callable[[float], None] = time.sleep) -> int:
    args = parse(argv)
    try:
        robot = connect(Go2RealConfig(network_interface=args.iface, backend=args.backend))
    except QuadrupedGPTError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    failed = False
    with robot:
        runner = RealSkillRunner(robot, speaker=default_speaker(args.speech_dir), sleep=sleep)
        for s in runner.watch(args.seconds)[:: max(1, int(0.2 / runner.config.poll_s))]:
            posture = runner.classify(s)
            print(f"height {s.body_height_m:.3f} m  rpy {[round(float(v), 3) for v in s.rpy]}  mode {s.mode}  "
                  f"posture {posture.value if posture else '?'}")
        if args.skills and not args.yes and ask(f"run {' '.join(args.skills)} on the robot? [y/N] ").strip() != "y":
            print("nothing run")
            return 0
        for name in args.skills:
            try:
                result = runner.run(name, {"text": args.say} if name == "speaking" else {})
            except QuadrupedGPTError as err:
                print(f"error: {name}: {err}", file=sys.stderr)
                return 1
            print(json.dumps(result.as_dict()))
            failed |= not result.ok
            if not result.ok:
                break
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
