"""The real-Go2 layer against a fake sport client and state feed (the hardware boundary; no robot here)."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from go2_fakes import FakeGo2

from quadrupedgpt.errors import RobotError, SkillError
from quadrupedgpt.robot.go2_dds.transport import cyclonedds_available
from quadrupedgpt.robot.go2_real import Go2RealConfig, RealGo2
from quadrupedgpt.robot.sport_state import SportState
from quadrupedgpt.robot.unitree_sdk import load_sdk, sdk_available
from quadrupedgpt.skills.real_runner import RealSkillRunner
from quadrupedgpt.skills.registry import Posture
from quadrupedgpt.skills.runner import SkillRunner


def connected(posture: str = "standing") -> tuple[RealGo2, FakeGo2]:
    fake = FakeGo2(posture=posture)
    robot = RealGo2(fake, Go2RealConfig(), clock=fake.clock)
    fake.robot = robot
    fake.sleep(0.01)                      # the first state message arrives
    return robot, fake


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


def test_state_loss_stops_then_damps_and_locks_out():
    robot, fake = connected()
    robot.move((0.3, 0.0, 0.0))
    fake.feed_on = False
    fake.sleep(0.4)
    assert robot.check_watchdog() and fake.names() == ["Move"]      # 0.4 s old: still fine
    fake.sleep(0.2)
    assert not robot.check_watchdog()
    assert fake.calls[1:] == [("Move", (0.0, 0.0, 0.0), fake.time_s), ("Damp", (), fake.time_s)]
    assert "state lost" in robot.fault
    assert not robot.check_watchdog() and len(fake.calls) == 3       # stops once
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
    assert fake.names() == ["Move", "Damp"] and fake.calls[0][1] == (0.0, 0.0, 0.0)


def test_ctrl_c_and_close_damp():
    robot, fake = connected()
    with pytest.raises(KeyboardInterrupt), robot:
        robot.move((0.2, 0.0, 0.0))
        raise KeyboardInterrupt
    assert fake.names()[-2:] == ["Move", "Damp"] and fake.calls[-2][1] == (0.0, 0.0, 0.0)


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
    assert fake.names() == ["Sit", "Move", "Damp"]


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
    robot = RealGo2(fake, Go2RealConfig(state_timeout_s=0.1, watchdog_period_s=0.01))
    robot.on_state_msg(fake.message())
    robot.start_watchdog()
    try:
        deadline = time.monotonic() + 2.0
        while "Damp" not in fake.names() and time.monotonic() < deadline:
            time.sleep(0.01)
    finally:
        robot.close()
    assert fake.names()[:2] == ["Move", "Damp"] and robot.fault.startswith("state lost")


def test_first_contact_cli_reads_state_then_asks_before_moving(capsys):
    from quadrupedgpt.skills.real_cli import main

    fake = FakeGo2()

    def connect(config):
        assert config.network_interface == "eth0"
        fake.posture = "standing"
        robot = RealGo2(fake, config, clock=fake.clock)
        fake.robot = robot
        fake.sleep(0.01)
        return robot

    assert main(["--iface", "eth0", "sit_down"], connect=connect, ask=lambda _: "n", sleep=fake.sleep) == 0
    out = capsys.readouterr().out
    assert "posture standing" in out and "nothing run" in out
    assert fake.names() == ["Move", "Damp"]                        # closed safely, never sat
    fake.calls.clear()
    assert main(["--iface", "eth0", "--yes", "sit_down", "stand_up"], connect=connect, sleep=fake.sleep) == 0
    assert fake.names() == ["Sit", "RiseSit", "Move", "Damp"]
    assert '"skill": "sit_down"' in capsys.readouterr().out
    fake.calls.clear()
    assert main(["--yes", "--iface", "eth0", "stand_up", "shake_body", "sit_down"], connect=connect,
                sleep=fake.sleep) == 0
    fake.posture = "sitting"
    assert main(["--yes", "--iface", "eth0", "sit_down"], connect=lambda c: fake.robot, sleep=fake.sleep) == 1
    assert "sit_down needs the robot standing" in capsys.readouterr().err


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
