"""The real-robot path against the simulated Go2 on loopback: ``quadrupedgpt sim-bridge`` in a subprocess,
the project's own DDS client (``RealGo2``, backend ``dds``) in this one. Every figure is measured from
the bridge's messages; nothing is faked."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from quadrupedgpt.errors import RobotError
from quadrupedgpt.robot.go2_dds.transport import cyclonedds_available, wait_matched

pytestmark = pytest.mark.skipif(not cyclonedds_available(), reason="cyclonedds (the [go2] extra) is not installed")
DOMAIN = 100 + os.getpid() % 100       # apart from any other bridge on this machine's loopback


@pytest.fixture(scope="module")
def node():
    from quadrupedgpt.robot.go2_dds.transport import DDSNode

    try:
        return DDSNode("lo", DOMAIN)
    except RobotError as err:
        pytest.skip(f"cyclonedds cannot create a participant on loopback here: {err}")


@pytest.fixture(scope="module")
def bridge(node):
    proc = subprocess.Popen([sys.executable, "-m", "quadrupedgpt.cli", "sim-bridge", "--world", "frontier_wall",
                             "--iface", "lo", "--domain", str(DOMAIN), "--seconds", "120"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        if line.strip() != "ready":
            pytest.fail(f"the bridge did not start: {line!r} {proc.stderr.read()[-2000:]}")
        yield proc
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGCONT)
            proc.send_signal(signal.SIGINT)
        try:
            proc.communicate(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()


@pytest.fixture(scope="module")
def robot(bridge):
    from quadrupedgpt.robot.go2_real import Go2RealConfig, RealGo2

    go2 = RealGo2.connect(Go2RealConfig(network_interface="lo", domain_id=DOMAIN, rpc_timeout_s=3.0,
                                        first_state_timeout_s=10.0))
    yield go2
    go2.close()


def wait_for(predicate, timeout_s: float, poll_s: float = 0.02) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(poll_s)
    return predicate()


def fresh(robot):
    """The newest state, None while it is stale (a loaded machine, a bridge that was just resumed)."""
    try:
        return robot.sport_state()
    except RobotError:
        return None


def state_where(robot, ok, timeout_s: float):
    """The first fresh state for which ``ok(state)`` holds within ``timeout_s``; None if none did."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        s = fresh(robot)
        if s is not None and ok(s):
            return s
        time.sleep(0.02)
    return None


def test_squat_down_then_stand_up_measured_from_sportmodestate(robot):
    from quadrupedgpt.skills.real_runner import RealSkillConfig, RealSkillRunner

    runner = RealSkillRunner(robot, RealSkillConfig(motion_s=2.2))
    start = robot.sport_state().body_height_m
    down = runner.run("squat_down")
    assert down.ok, down.reason
    assert down.data["final"]["body_height_m"] < start - 0.1 and down.data["final"]["mode"] == 5
    up = runner.run("stand_up")
    assert up.ok, up.reason
    assert up.data["calls"] == ["StandUp", "BalanceStand"] and up.data["final"]["body_height_m"] > 0.26


def test_move_walks_two_metres_by_the_bridges_odometry(robot):
    from quadrupedgpt.robot.go2_dds import sport_api as api

    start = robot.sport_state().position.copy()
    t0 = time.monotonic()
    while time.monotonic() - t0 < 10.0:
        robot.move((0.5, 0.0, 0.0))
        time.sleep(0.1)
        if robot.sport_state().position[0] - start[0] >= 2.0:
            break
    s = robot.sport_state()
    walked = s.position - start
    assert walked[0] >= 2.0 and abs(walked[1]) < 0.3, walked
    assert s.mode == api.MODE_LOCOMOTION and s.body_height_m > 0.22
    robot.motion("StopMove")
    assert wait_for(lambda: robot.sport_state().mode == api.MODE_BALANCE_STAND, 4.0)
    assert np.linalg.norm(robot.sport_state().velocity[:2]) < 0.1


def test_a_lowcmd_with_a_bad_crc_is_dropped_and_a_good_one_drives_the_motors(node, robot):
    from quadrupedgpt.robot.command import MotorCommand
    from quadrupedgpt.robot.go2_dds import messages as M
    from quadrupedgpt.robot.go2_dds import sport_api as api
    from quadrupedgpt.robot.go2_dds.crc import lowstate_crc
    from quadrupedgpt.robot.go2_dds.lowcmd import to_lowcmd
    from quadrupedgpt.robot.go2_dds.transport import take_valid
    from quadrupedgpt.robot.sport_state import UNITREE_JOINTS

    got: list = []
    low = node.reader(api.LOWSTATE_TOPIC, M.LowState_, on_sample=got.append)   # every message, as it comes
    status = node.reader(api.BRIDGE_STATUS_TOPIC, M.BridgeStatus_)             # the newest only
    writer = node.writer(api.LOWCMD_TOPIC, M.LowCmd_)
    assert wait_matched(writer, 3.0) and wait_for(lambda: len(got) > 10, 3.0)
    n0, t0 = len(got), time.monotonic()
    time.sleep(1.0)
    rate_hz = (len(got) - n0) / (time.monotonic() - t0)
    assert rate_hz > 150, rate_hz                         # 500 Hz asked; a loaded 2-core machine gives less
    assert all(m.crc == lowstate_crc(m) for m in got[-20:])

    def joints() -> np.ndarray:
        return np.array([got[-1].motor_state[int(u)].q for u in UNITREE_JOINTS])

    def counters():
        msgs = take_valid(status, 100)
        return msgs[-1] if msgs else None

    q0 = joints()
    target = q0 + np.tile([0.0, 0.25, 0.0], 4)            # every thigh 0.25 rad further forward
    command = MotorCommand(q=target, dq=0.0, kp=80.0, kd=2.0, tau=0.0)
    before = wait_for_status(counters)
    bad = to_lowcmd(command)
    bad.crc ^= 0x1
    for _ in range(25):
        writer.write(bad)
        time.sleep(0.01)
    time.sleep(0.3)
    after = wait_for_status(counters)
    assert after.lowcmd_bad_crc - before.lowcmd_bad_crc == 25 and after.lowcmd_accepted == before.lowcmd_accepted
    assert after.control != "lowcmd" and np.abs(joints() - q0).max() < 0.05
    good = to_lowcmd(command)
    for _ in range(50):
        writer.write(good)
        time.sleep(0.01)
    final = wait_for_status(counters)
    assert final.control == "lowcmd" and final.lowcmd_accepted > before.lowcmd_accepted
    thighs = joints()[1::3]
    low.set_listener(None)
    assert np.all(np.abs(thighs - target[1::3]) < 0.1), thighs - target[1::3]


def wait_for_status(read, timeout_s: float = 2.0):
    """The newest bridge status that arrived after this call (the bridge sends one every 0.1 s)."""
    read()
    time.sleep(0.15)
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        msg = read()
        if msg is not None:
            return msg
        time.sleep(0.02)
    raise AssertionError("no bridge status")


def walk(robot, vx: float, timeout_s: float = 12.0) -> bool:
    """Send Move(vx) every 0.1 s until the bridge reports walking at ≥ vx/2; False if it never does."""
    from quadrupedgpt.robot.go2_dds import sport_api as api

    end = time.monotonic() + timeout_s        # from lying or damped the bridge stands up first
    while time.monotonic() < end:
        robot.move((vx, 0.0, 0.0))
        time.sleep(0.1)
        s = fresh(robot)
        if s is not None and s.mode == api.MODE_LOCOMOTION and s.velocity[0] > vx / 2:
            return True
    return False


class Recorder:
    """Every ``rt/sportmodestate`` from now on: (arrival s, mode, body height m, max |roll|, |pitch| rad)."""

    def __init__(self, node):
        from quadrupedgpt.robot.go2_dds import messages as M
        from quadrupedgpt.robot.go2_dds import sport_api as api

        self.rows: list[tuple[float, int, float, float]] = []
        self.msgs: list = []
        self.reader = node.reader(api.SPORT_STATE_TOPIC, M.SportModeState_, on_sample=self._on)

    def _on(self, m) -> None:
        self.msgs.append(m)
        self.rows.append((time.monotonic(), int(m.mode), float(m.body_height),
                          max(abs(m.imu_state.rpy[0]), abs(m.imu_state.rpy[1]))))

    def close(self) -> np.ndarray:
        self.reader.set_listener(None)
        return np.array(self.rows)


def lay_down_safely(rows: np.ndarray) -> str:
    """Check recorded states: lie-down mode before damping, level all the way, lowered over > 0.5 s."""
    from quadrupedgpt.robot.go2_dds import sport_api as api

    t, mode, height, tilt = rows.T
    first_damp = int(np.argmax(mode == api.MODE_DAMPING))
    assert mode[first_damp] == api.MODE_DAMPING, sorted(set(mode))
    lying = mode[:first_damp] == api.MODE_LIE_DOWN
    assert lying.any(), sorted(set(mode[:first_damp]))          # StandDown had finished before Damp
    assert height[:first_damp][lying].max() < 0.18 and height[-1] < 0.18
    assert tilt.max() < 0.3, tilt.max()                            # no fall: level all the way down
    down_s = t[np.argmax(height < 0.18)] - t[np.argmax(mode != api.MODE_LOCOMOTION)]
    assert down_s > 0.5, down_s                                    # lowered, not dropped
    return (f"body {height[0]:.3f} -> {height[-1]:.3f} m in {down_s:.2f} s, max tilt {tilt.max():.3f} rad, "
            f"{lying.sum()} lie-down messages before Damp")


@contextlib.contextmanager
def injector():
    """tests/sportstate_injector.py in its own process, ready; yields ``send(line)``."""
    inj = subprocess.Popen([sys.executable, os.path.join(os.path.dirname(__file__), "sportstate_injector.py"),
                            str(DOMAIN)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

    def send(line: str) -> str:
        inj.stdin.write(line + "\n")
        inj.stdin.flush()
        return line

    try:
        assert inj.stdout.readline().strip() == "ready"
        send.answer = inj.stdout.readline
        yield send
    finally:
        inj.stdin.close()
        inj.wait(timeout=10)


def frozen_until_fault(bridge, robot, then=lambda: None, timeout_s: float = 5.0) -> tuple[float, dict]:
    """Freeze the bridge (SIGSTOP), call ``then``, wait for the robot's fault, let the bridge run again;
    the seconds from freezing to the fault and ``robot.stats()`` at the fault."""
    os.kill(bridge.pid, signal.SIGSTOP)
    try:
        t0 = time.monotonic()
        then()
        assert wait_for(lambda: robot.fault is not None, timeout_s)
        return time.monotonic() - t0, robot.stats()
    finally:
        os.kill(bridge.pid, signal.SIGCONT)


def test_out_of_order_and_late_state_is_ignored_and_late_state_trips_the_watchdog(bridge, robot):
    """Old messages injected on rt/sportmodestate beside the bridge's (tests/sportstate_injector.py, its
    own process) are ignored and counted; then the bridge freezes and a stalling link delivers its state
    later and later (stamps advance at a tenth of the time, 200 Hz): accepted while < 0.5 s behind, then
    ignored as late, and the watchdog stops the robot although messages keep arriving."""
    from quadrupedgpt.robot.go2_dds import sport_api as api

    robot.clear_fault()
    assert state_where(robot, lambda s: True, 5.0) is not None and robot.check_watchdog()
    with injector() as send:
        time.sleep(1.0)                                  # it keeps the last 200 messages (1 s)
        before = dict(robot.monitor.counts)
        send("old 40")
        assert send.answer().startswith("done 40")
        assert wait_for(lambda: robot.monitor.counts["out_of_order"] - before["out_of_order"] >= 40, 3.0)
        assert robot.check_watchdog() and robot.fault is None
        late0 = robot.monitor.counts["late"]
        fired_s, _ = frozen_until_fault(bridge, robot, lambda: send("stall 3.0"))
        assert send.answer().startswith("done")
    late = robot.monitor.counts["late"] - late0
    assert "late" in robot.fault and late > 10, (robot.fault, late)
    assert 0.8 < fired_s < 2.5, fired_s              # ~0.55 s accepted, then 0.5 s of late messages
    print(f"{late} stalled messages ignored as late; watchdog after {fired_s:.2f} s: {robot.fault}")
    assert state_where(robot, lambda s: s.mode == api.MODE_DAMPING, 15.0) is not None
    robot.clear_fault()


def test_a_slow_state_stream_stops_the_robot_and_says_the_rate(bridge, robot):
    """The bridge freezes while a link that is on time but slow keeps the state fresh (the injector
    republishes its newest message at 20 Hz, stamps advancing with the time): never 0.5 s without state,
    so no "state lost", but the fresh rate stays below min_state_hz (50 Hz) and the watchdog stops."""
    from quadrupedgpt.robot.go2_dds import sport_api as api

    robot.clear_fault()
    assert state_where(robot, lambda s: True, 5.0) is not None and robot.check_watchdog()
    healthy = robot.stats()
    robot.motion("StandUp")                        # a command, so that the stop sequence runs again
    with injector() as send:
        time.sleep(0.5)                            # it has the bridge's newest message
        send("slow 20 3.0")
        time.sleep(0.3)                            # older than the bridge's while it runs: out of order
        fired_s, slow = frozen_until_fault(bridge, robot)
        assert send.answer().startswith("done")
    assert robot.fault.startswith("state rate low") and "below min_state_hz 50 Hz" in robot.fault, robot.fault
    assert robot.stop_reason == robot.fault and slow["state_hz"] < 50 < healthy["state_hz"], (healthy, slow)
    assert 0.4 < fired_s < 3.0, fired_s             # ~0.2 s for the window to drain, then 0.5 s low
    print(f"healthy {healthy}; slow {slow}; stopped after {fired_s:.2f} s: {robot.fault}")
    assert state_where(robot, lambda s: s.mode == api.MODE_DAMPING, 15.0) is not None
    robot.clear_fault()


def test_ctrl_c_mid_walk_lies_the_robot_down_and_says_why(node, bridge):
    from quadrupedgpt.robot.go2_real import Go2RealConfig, RealGo2

    rec = None
    with pytest.raises(KeyboardInterrupt), RealGo2.connect(Go2RealConfig(
            network_interface="lo", domain_id=DOMAIN, rpc_timeout_s=3.0, first_state_timeout_s=10.0)) as go2:
        assert walk(go2, 0.4), "the bridge did not start walking"
        rec = Recorder(node)
        for _ in range(5):
            go2.move((0.4, 0.0, 0.0))
            time.sleep(0.1)
        signal.raise_signal(signal.SIGINT)                 # Ctrl-C in the middle of the Move loop
        go2.move((0.4, 0.0, 0.0))
    assert go2.fault == "interrupted (Ctrl-C)" == go2.stop_reason
    from quadrupedgpt.robot.go2_dds import sport_api as api

    assert state_where(go2, lambda s: s.mode == api.MODE_DAMPING, 10.0) is not None
    time.sleep(0.3)
    print("Ctrl-C mid-walk:", lay_down_safely(rec.close()))


def test_the_watchdog_stops_a_walk_lies_down_then_damps(node, bridge, robot):
    """Mid-walk the bridge freezes (SIGSTOP): the watchdog's one stop sequence — StopMove, StandDown,
    then Damp 3 s later — reaches it once it runs again, and the body comes down without falling."""
    from quadrupedgpt.robot.go2_dds import sport_api as api

    assert robot.check_watchdog() and robot.fault is None
    assert walk(robot, 0.4), "the bridge did not start walking"
    rec = Recorder(node)
    fired_s, _ = frozen_until_fault(bridge, robot, timeout_s=3.0)   # the simulated robot freezes: no state
    assert "state lost" in robot.fault and 0.4 < fired_s < 1.5, (robot.fault, fired_s)
    with pytest.raises(RobotError, match="stopped for safety"):
        robot.move((0.3, 0.0, 0.0))
    assert state_where(robot, lambda s: s.mode == api.MODE_DAMPING, 15.0) is not None
    time.sleep(0.5)
    print(f"watchdog fired after {fired_s:.2f} s;", lay_down_safely(rec.close()))
    robot.clear_fault()
    bridge.send_signal(signal.SIGINT)
    out, err = bridge.communicate(timeout=40)          # a loaded 2-core machine: it catches up first
    stats = json.loads(out.strip().splitlines()[-1])
    assert bridge.returncode == 0 and stats["lowcmd_bad_crc"] >= 25 and stats["lowstate_sent"] > 0
    assert err.rfind("request StopMove") < err.rfind("request StandDown") < err.rfind("request Damp")
    assert "fell" not in err, err[-2000:]
