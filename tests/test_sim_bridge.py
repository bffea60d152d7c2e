"""The real-robot path against the simulated Go2 on loopback: ``quadrupedgpt sim-bridge`` in a subprocess,
the project's own DDS client (``RealGo2``, backend ``dds``) in this one. Every figure is measured from
the bridge's messages; nothing is faked."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from quadrupedgpt.errors import RobotError
from quadrupedgpt.robot.go2_dds.transport import cyclonedds_available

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
    from quadrupedgpt.robot.go2_dds.transport import take_valid, wait_matched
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


def test_the_watchdog_fires_when_the_bridge_stops_publishing(bridge, robot):
    from quadrupedgpt.robot.go2_dds import sport_api as api

    assert robot.check_watchdog() and robot.fault is None
    os.kill(bridge.pid, signal.SIGSTOP)                    # the simulated robot freezes: no more state
    t0 = time.monotonic()
    try:
        assert wait_for(lambda: robot.fault is not None, 3.0)
        fired_s = time.monotonic() - t0
    finally:
        os.kill(bridge.pid, signal.SIGCONT)
    assert "state lost" in robot.fault and 0.4 < fired_s < 1.5, (robot.fault, fired_s)
    with pytest.raises(RobotError, match="stopped for safety"):
        robot.move((0.3, 0.0, 0.0))
    # the watchdog's Damp reached the bridge once it ran again: the motors went soft, the body sank
    damped = state_where(robot, lambda s: s.mode == api.MODE_DAMPING, 5.0)
    assert damped is not None
    assert state_where(robot, lambda s: s.body_height_m < damped.body_height_m - 0.05, 3.0) is not None
    robot.clear_fault()
    bridge.send_signal(signal.SIGINT)
    out, _ = bridge.communicate(timeout=40)          # a loaded 2-core machine: it catches up first
    stats = json.loads(out.strip().splitlines()[-1])
    assert bridge.returncode == 0 and stats["lowcmd_bad_crc"] >= 25 and stats["lowstate_sent"] > 0
