"""A second publisher on ``rt/sportmodestate`` beside the sim bridge, in its own process (a writer and
a listening reader of one topic in one process deadlock: delivery is local, on the writer's thread).

    python tests/sportstate_injector.py DOMAIN

Reads the bridge's newest messages (polled, no listener); on each line of stdin: ``old N`` republishes
N of them 0.3 s later (out of order), ``stall S`` republishes the newest one for S seconds at 200 Hz with stamps
that advance at a tenth of the time (a stalling link), ``slow HZ S`` republishes it for S seconds at HZ with
stamps that advance with the time (a link that is on time but slow); prints ``done K`` after each.
"""

from __future__ import annotations

import sys
import time

from quadrupedgpt.robot.go2_dds import messages as M
from quadrupedgpt.robot.go2_dds import sport_api as api
from quadrupedgpt.robot.go2_dds.transport import DDSNode, take_valid, wait_matched
from quadrupedgpt.robot.state_monitor import stamp_seconds


def main(domain: int) -> None:
    node = DDSNode("lo", domain)
    reader = node.reader(api.SPORT_STATE_TOPIC, M.SportModeState_, depth=200)
    writer = node.writer(api.SPORT_STATE_TOPIC, M.SportModeState_)
    wait_matched(writer, 5.0)
    print("ready", flush=True)
    for line in sys.stdin:
        what, *args = line.split()
        k, kept = 0, take_valid(reader, 200)
        if what == "old":
            time.sleep(0.3)
            for m in kept[:int(args[0])]:
                writer.write(m)
                k += 1
                time.sleep(0.005)
        elif what in ("stall", "slow"):
            hz, seconds = (200.0, float(args[0])) if what == "stall" else map(float, args)
            pace = 0.1 if what == "stall" else 1.0
            last = kept[-1]
            t0, stamp0 = time.monotonic(), stamp_seconds(last)
            while time.monotonic() - t0 < seconds:
                stamp = stamp0 + pace * (time.monotonic() - t0)
                last.stamp = M.TimeSpec_(sec=int(stamp), nanosec=int((stamp % 1.0) * 1e9))
                writer.write(last)
                k += 1
                time.sleep(1.0 / hz)
        print(f"done {k}", flush=True)


if __name__ == "__main__":
    main(int(sys.argv[1]))
