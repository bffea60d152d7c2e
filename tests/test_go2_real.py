"""The real-Go2 layer against a fake sport client and state feed (the hardware boundary; no robot here)."""

from __future__ import annotations

import logging
import re

import numpy as np
import pytest
from go2_fakes import FakeGo2

from quadrupedgpt.errors import ConfigError, RobotError, SkillError
from quadrupedgpt.robot.go2_dds.transport import cyclonedds_available
from quadrupedgpt.robot.go2_real import Go2RealConfig, RealGo2
from quadrupedgpt.robot.sport_state import SportState
from quadrupedgpt.robot.unitree_sdk import load_sdk, sdk_available
from quadrupedgpt.skills.real_runner import RealSkillRunner
from quadrupedgpt.skills.registry import Posture
from quadrupedgpt.skills.runner import SkillRunner


def connected(posture: str = "standing") -> tuple[RealGo2, FakeGo2]:
    fake = FakeGo2(posture=posture)
    robot = RealGo2(fake, Go2RealConfig(), clock=fake.clock, sleep=fake.sleep)
    fake.robot = robot
    fake.sleep(0.01)                      # the first state message arrives
    return robot, fake


STOP = ["StopMove", "StandDown", "Damp"]   # the one stop sequence, with the default config


def test_state_message_is_reordered_and_converted():
    robot, _ = connected()
    s = robot.sport_state()
    assert s.body_height_m == pytest.approx(0.32)
    # Unitree's first foot is FR (y < 0); ours is FL (y > 0)
    assert s.feet_body[0, 1] > 0 and s.feet_body[1, 1] < 0
    np.testing.assert_allclose(s.foot_force_raw, [21, 20, 23, 22])
    rs = robot.state()
    np.testing.assert_allclose(rs.foot_pos[:, 2], 0.0, atol=1e-9)   # feet at body height below the base
    np.testing.assert_allclose(rs.base_ang_vel, [0, 0, 0.1])
    with pytest.raises(RobotError, match="malformed"):
        SportState.from_msg(object(), 0.0)


def test_velocity_is_clipped_with_a_warning(caplog):
    robot, fake = connected()
    with caplog.at_level(logging.WARNING):
        sent = robot.move((2.0, -1.0, 0.5))
    assert fake.calls[-1][:2] == ("Move", (0.6, -0.3, 0.5))
    assert (sent.vx, sent.vy, sent.wz) == (0.6, -0.3, 0.5) and robot.clip_count == 1
    assert "clipped" in caplog.text
    robot.move((0.2, 0.0, -0.3))
    assert fake.calls[-1][:2] == ("Move", (0.2, 0.0, -0.3)) and robot.clip_count == 1
    with pytest.raises(RobotError, match="finite"):
        robot.move((float("nan"), 0.0, 0.0))


def test_state_loss_stops_walking_lies_down_then_damps_and_locks_out():
    robot, fake = connected()
    robot.move((0.3, 0.0, 0.0))
    fake.feed_on = False
    fake.sleep(0.4)
    assert robot.check_watchdog() and fake.names() == ["Move"]      # 0.4 s old: still fine
    fake.sleep(0.2)
    t_fire = fake.time_s
    assert not robot.check_watchdog()
    # StopMove at once, StandDown after stop_walk_s, Damp after lie_down_s more: time-based, no state
    assert [c[0] for c in fake.calls[1:]] == STOP
    assert [round(c[2] - t_fire, 6) for c in fake.calls[1:]] == [0.0, 1.0, 4.0]
    assert fake.posture == "lying"
    assert "state lost" in robot.fault and robot.stop_reason == robot.fault
    assert not robot.check_watchdog() and len(fake.calls) == 4       # stops once
    robot.close()
    assert len(fake.calls) == 4                                      # close: already stopped
    fake.feed_on = True
    fake.sleep(0.05)
    with pytest.raises(RobotError, match="stopped for safety"):
        robot.move((0.3, 0.0, 0.0))
    assert all(c[1] != (0.3, 0.0, 0.0) for c in fake.calls[1:])
    robot.clear_fault()
    robot.move((0.1, 0.0, 0.0))
    assert fake.calls[-1][:2] == ("Move", (0.1, 0.0, 0.0))


def test_a_move_on_stale_state_is_refused():
    robot, fake = connected()
    fake.feed_on = False
    fake.sleep(0.7)
    with pytest.raises(RobotError, match="old"):
        robot.move((0.3, 0.0, 0.0))
    assert fake.names() == STOP and "without fresh state" in robot.fault


def stamped(fake: FakeGo2, stamp_s: float):
    msg = fake.message()
    msg.stamp.sec, msg.stamp.nanosec = int(stamp_s), round((stamp_s % 1.0) * 1e9)
    return msg


def test_out_of_order_and_late_state_is_ignored_and_counted():
    robot, fake = connected()
    fake.sleep(0.2)
    newest = robot.sport_state().received_s
    robot.on_state_msg(stamped(fake, fake.time_s - 0.1))          # older than the newest accepted
    robot.on_state_msg(stamped(fake, fake.time_s))                # the same stamp again
    assert robot.monitor.counts["out_of_order"] == 2 and robot.sport_state().received_s == newest
    fake.feed_on = False
    last_stamp = fake.time_s
    for k in range(1, 25):          # a stalling link: in order, stamps advance at a tenth of the time
        fake.time_s += 0.05
        robot.on_state_msg(stamped(fake, last_stamp + 0.005 * k))
        if k == 10:                 # 0.5 s on, the messages are 0.45 s behind: still accepted
            assert robot.check_watchdog() and robot.monitor.counts["late"] == 0
    assert robot.monitor.counts["late"] == 13                     # from k = 12, 0.54 s behind, on
    assert not robot.check_watchdog() and fake.names() == STOP    # late state is no state
    assert "no fresh rt/sportmodestate message for 0.65 s (13 late and 2 out-of-order" in robot.fault
    unstamped = RealGo2(fake, Go2RealConfig(), clock=fake.clock, sleep=fake.sleep)
    for _ in range(3):
        unstamped.on_state_msg(stamped(fake, 0.0))                # a sender without stamps: checks off
    assert unstamped.monitor.counts["unstamped"] == 3 == unstamped.monitor.counts["accepted"]


def test_monitor_reports_rates_and_age_percentiles():
    from quadrupedgpt.robot.state_monitor import StateMonitor

    m = StateMonitor(max_age_s=0.5, rate_window_s=0.25)
    assert m.stats(0.0)["state_hz"] is None and m.stats(0.0)["age_p50_ms"] is None
    for i in range(1, 201):          # 200 Hz; the robot's clock 1000 s ahead; delays 0..9 ms over the baseline
        assert m.check(1000.0 + 0.005 * i, 0.005 * i + 0.001 * (i % 10)) is None
    assert m.rate_hz(1.0) == pytest.approx(200.0, abs=4.1) == m.rate_hz(1.0, fresh=False)
    assert m.check(1000.0 + 0.005 * 100, 1.0) == "out of order"
    assert m.check(1000.0 + 1.004, 1.004 + 0.6) == "late"
    st = m.stats(1.6)
    assert st["received"] == 202 and st["accepted"] == 200 and st["late"] == 1 and st["out_of_order"] == 1
    assert st["age_samples"] == 201 and st["age_max_ms"] == pytest.approx(600.0)   # the late one counts
    assert st["age_p50_ms"] == pytest.approx(4.0, abs=0.01) and st["age_p95_ms"] == pytest.approx(9.0, abs=0.01)
    assert st["state_hz"] == 0.0 and st["received_hz"] == 4.0       # in the last 0.25 s: the late one only
    assert st["mean_state_hz"] == pytest.approx(200 / 1.594, abs=0.1)   # first at 0.006 s


def test_a_slow_state_stream_stops_the_robot_and_says_the_rate():
    robot, fake = connected()
    robot.move((0.3, 0.0, 0.0))
    for _ in range(20):
        fake.sleep(0.05)
        assert robot.check_watchdog()
    assert robot.stats()["state_hz"] == pytest.approx(100.0, abs=4.1)
    fake.feed_hz = 20.0                  # fresh and in order, never 0.5 s without state: at 20 Hz
    t_slow = fake.time_s
    for _ in range(40):
        fake.sleep(0.05)
        robot.sport_state()              # fresh all along
        if not robot.check_watchdog():
            break
    assert fake.names() == ["Move", *STOP] and robot.stop_reason == robot.fault
    # the 0.25 s window falls below 50 Hz 0.2 s on (9 messages: 36 Hz), then 0.5 s of low rate
    fired_s = fake.calls[1][2] - t_slow
    assert 0.65 < fired_s < 0.8, fired_s
    assert re.fullmatch(r"state rate low: 2[04]\.0 Hz of fresh rt/sportmodestate over the last 0\.25 s, below "
                        r"min_state_hz 50 Hz for 0\.5\d s \(0 late and 0 out-of-order messages ignored\)",
                        robot.fault), robot.fault
    assert robot.stats()["state_hz"] == pytest.approx(20.0, abs=4.1)
    with pytest.raises(RobotError, match="stopped for safety: state rate low"):
        robot.move((0.1, 0.0, 0.0))
    robot.clear_fault()                  # still slow: allowed again for low_rate_s, then stopped again
    assert robot.check_watchdog()
    fake.sleep(0.55)
    assert not robot.check_watchdog() and robot.fault.startswith("state rate low")
    off = RealGo2(fake, Go2RealConfig(min_state_hz=0.0), clock=fake.clock, sleep=fake.sleep)
    fake.robot = off
    for _ in range(40):
        fake.sleep(0.05)
        assert off.check_watchdog()      # min_state_hz 0: the rate check is off


def test_rate_settings_are_checked():
    with pytest.raises(ConfigError, match="min_state_hz must be >= 0"):
        Go2RealConfig(min_state_hz=-1.0)
    with pytest.raises(ConfigError, match="low_rate_s must be within"):
        Go2RealConfig(low_rate_s=0.0)
    with pytest.raises(ConfigError, match="rate_window_s must be within"):
        Go2RealConfig(rate_window_s=float("nan"))


def test_ctrl_c_lies_down_then_damps_and_says_why():
    robot, fake = connected()
    with pytest.raises(KeyboardInterrupt), robot:
        robot.move((0.2, 0.0, 0.0))
        raise KeyboardInterrupt
    assert fake.names() == ["Move", *STOP] and fake.posture == "lying"
    assert robot.fault == "interrupted (Ctrl-C)" == robot.stop_reason


def test_a_second_ctrl_c_during_the_stop_damps_at_once():
    robot, fake = connected()
    robot.move((0.2, 0.0, 0.0))

    def impatient(dt: float) -> None:
        fake.sleep(dt)
        if fake.names()[-1] == "StandDown":
            raise KeyboardInterrupt
    robot.sleep = impatient
    with pytest.raises(KeyboardInterrupt):
        robot.stop("test")
    assert fake.names() == ["Move", *STOP] and fake.calls[-1][2] - fake.calls[-2][2] < 0.1


def test_stop_posture_balance_stand_stays_standing_and_bad_values_are_refused():
    fake = FakeGo2()
    robot = RealGo2(fake, Go2RealConfig(stop_posture="BalanceStand"), clock=fake.clock, sleep=fake.sleep)
    robot.close()
    assert fake.names() == ["StopMove", "BalanceStand"] and fake.posture == "standing"
    with pytest.raises(ConfigError, match="allowed: StandDown, BalanceStand"):
        Go2RealConfig(stop_posture="Damp")
    with pytest.raises(ConfigError, match="lie_down_s"):
        Go2RealConfig(lie_down_s=-1.0)


def test_an_error_in_the_block_is_the_fault():
    robot, fake = connected()
    with pytest.raises(ValueError), robot:
        raise ValueError("planner gave up")
    assert robot.fault == "ValueError: planner gave up" and fake.names() == STOP


def test_error_codes_and_unknown_motions_are_robot_errors():
    robot, fake = connected()
    fake.return_code = 3104
    with pytest.raises(RobotError, match="Sit returned error code 3104"):
        robot.motion("Sit")
    with pytest.raises(RobotError, match="unknown sport motion 'Backflip'"):
        robot.motion("Backflip")


def runner(posture: str = "standing") -> tuple[RealSkillRunner, FakeGo2]:
    robot, fake = connected(posture)
    return RealSkillRunner(robot, sleep=fake.sleep), fake


def test_skills_map_to_sport_calls_and_are_measured():
    r, fake = runner()
    assert isinstance(r, SkillRunner) and r.posture() == Posture.STANDING
    res = r.run("sit_down")
    assert res.ok and fake.names() == ["Sit"] and res.data["posture"] == "sitting"
    assert res.end_s - res.start_s == pytest.approx(3.0, abs=0.06)
    res = r.run("stand_up")
    assert res.ok and fake.names()[-1] == "RiseSit" and res.data["calls"] == ["RiseSit"]
    assert r.run("squat_down").ok and fake.names()[-1] == "StandDown"
    res = r.run("stand_up")
    assert res.ok and fake.names()[-2:] == ["StandUp", "BalanceStand"]
    res = r.run("greet")
    assert res.ok and fake.names()[-1] == "Hello" and res.data["paw_rise_m"] == pytest.approx(0.12)
    assert res.data["speech"]["text"] == "Hello!"
    res = r.run("shake_body")
    rolls = [c[1][0] for c in fake.calls if c[0] == "Euler"]
    assert res.ok and rolls == [0.25, -0.25] * 4 + [0.0]
    assert res.data["roll_amplitude_rad"] == pytest.approx(0.25, abs=0.01)


def test_a_fallen_robot_recovers_with_recovery_stand():
    r, fake = runner("fallen")
    assert r.posture() is None
    with pytest.raises(SkillError, match="sit_down needs the robot standing"):
        r.run("sit_down")
    assert fake.names() == []
    res = r.run("stand_up")
    assert res.ok and fake.names() == ["RecoveryStand"]


def test_a_motion_that_does_not_happen_is_reported():
    r, fake = runner()
    fake.__dict__["Sit"] = lambda: fake._record("Sit")       # accepted, but the robot keeps standing
    res = r.run("sit_down")
    assert not res.ok and "standing, not sitting" in res.reason


def test_state_loss_during_a_skill_aborts_it():
    r, fake = runner()
    real_sleep = fake.sleep

    def sleep_then_cut(dt: float) -> None:
        real_sleep(dt)
        if fake.time_s > 101.0:
            fake.feed_on = False

    r.sleep = sleep_then_cut
    with pytest.raises(RobotError, match="state lost"):
        r.run("sit_down")
    assert fake.names() == ["Sit", *STOP]


@pytest.mark.skipif(sdk_available(), reason="unitree_sdk2py is installed here")
def test_missing_sdk_explains_the_install():
    with pytest.raises(RobotError) as err:
        load_sdk()
    text = str(err.value)
    assert "b2" in text and "--no-deps" in text and "unitree_sdk2_python" in text and 'backend "dds"' in text
    with pytest.raises(RobotError, match="not installed"):
        RealGo2.connect(Go2RealConfig(network_interface="eth0", backend="unitree_sdk2py"))
    with pytest.raises(RobotError, match="unknown Go2 backend 'ros'; allowed: dds, unitree_sdk2py"):
        RealGo2.connect(Go2RealConfig(backend="ros"))


def test_watchdog_thread_damps_on_real_time_state_loss():
    import time

    fake = FakeGo2()
    robot = RealGo2(fake, Go2RealConfig(state_timeout_s=0.1, watchdog_period_s=0.01, stop_walk_s=0.05,
                                        lie_down_s=0.05))
    robot.on_state_msg(fake.message())
    robot.start_watchdog()
    try:
        deadline = time.monotonic() + 2.0
        while "Damp" not in fake.names() and time.monotonic() < deadline:
            time.sleep(0.01)
    finally:
        robot.close()
    assert fake.names() == STOP and robot.fault.startswith("state lost")


def test_first_contact_cli_reads_state_then_asks_before_moving(capsys):
    from quadrupedgpt.skills.real_cli import main

    fake = FakeGo2()

    def connect(config):
        assert config.network_interface == "eth0"
        fake.posture = "standing"
        robot = RealGo2(fake, config, clock=fake.clock, sleep=fake.sleep)
        fake.robot = robot
        fake.sleep(0.01)
        return robot

    assert main(["--iface", "eth0", "sit_down"], connect=connect, ask=lambda _: "n", sleep=fake.sleep) == 0
    out = capsys.readouterr().out
    assert "posture standing" in out and "nothing run" in out
    assert fake.names() == STOP                                    # closed safely, never sat
    fake.calls.clear()
    assert main(["--iface", "eth0", "--yes", "sit_down", "stand_up"], connect=connect, sleep=fake.sleep) == 0
    assert fake.names() == ["Sit", "RiseSit", *STOP]
    assert '"skill": "sit_down"' in capsys.readouterr().out
    fake.calls.clear()
    assert main(["--yes", "--iface", "eth0", "stand_up", "shake_body", "sit_down"], connect=connect,
                sleep=fake.sleep) == 0
    fake.posture = "sitting"
    assert main(["--yes", "--iface", "eth0", "sit_down"], connect=lambda c: fake.robot, sleep=fake.sleep) == 1
    assert "sit_down needs the robot standing" in capsys.readouterr().err


def test_first_contact_cli_prints_the_state_stream_and_why_it_stopped(capsys):
    import json

    from quadrupedgpt.skills.real_cli import main

    fake = FakeGo2()

    def connect(config):
        robot = RealGo2(fake, config, clock=fake.clock, sleep=fake.sleep)
        fake.robot = robot
        fake.sleep(0.01)
        return robot

    assert main(["--iface", "eth0", "--yes", "sit_down"], connect=connect, sleep=fake.sleep) == 0
    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    stream = report["state_stream"]
    assert report["fault"] is None and report["stop_reason"] == "closing the connection"
    assert stream["state_hz"] == pytest.approx(100.0, abs=4.1) and stream["late"] == 0
    assert stream["age_samples"] > 300 and stream["age_p99_ms"] == pytest.approx(0.0, abs=1e-3)
    fake.calls.clear()
    fake.feed_hz = 20.0                                            # a link that keeps up at 20 Hz only
    assert main(["--iface", "eth0", "--seconds", "2"], connect=connect, sleep=fake.sleep) == 1
    captured = capsys.readouterr()
    report = json.loads(captured.out.strip().splitlines()[-1])
    assert "error: skill aborted: state rate low" in captured.err
    assert report["fault"].startswith("state rate low") and report["stop_reason"] == report["fault"]
    assert report["state_stream"]["mean_state_hz"] < 50 and fake.names() == STOP


@pytest.mark.skipif(sdk_available(), reason="unitree_sdk2py is installed here")
def test_first_contact_cli_without_sdk_exits_2(capsys):
    from quadrupedgpt.skills.real_cli import main

    assert main(["--iface", "eth0", "--backend", "unitree_sdk2py"]) == 2
    assert "unitree_sdk2_python" in capsys.readouterr().err


@pytest.mark.skipif(not cyclonedds_available(), reason="cyclonedds (the [go2] extra) is not installed")
def test_first_contact_cli_on_a_missing_interface_exits_2(capsys):
    from quadrupedgpt.skills.real_cli import main

    assert main(["--iface", "nosuchnic0"]) == 2
    err = capsys.readouterr().err
    assert "could not open DDS domain 0 on interface 'nosuchnic0'" in err and "interfaces here:" in err
