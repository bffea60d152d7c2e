"""The built-in skills on the MuJoCo Go2: measured outcomes, torque limits, no teleporting, preconditions.

Ground truth is read straight from MuJoCo's ``MjData`` (base pose, foot geoms, actuator forces) by a
probe called at every physics step, not from the runner's own measurements.
"""

from __future__ import annotations

import shutil
import wave

import numpy as np
import pytest

from quadrupedgpt.errors import SkillError
from quadrupedgpt.skills.motion import PostureGains
from quadrupedgpt.skills.registry import Posture
from quadrupedgpt.skills.runner import SkillRunner
from quadrupedgpt.skills.sim_runner import SimSkillConfig, SimSkillRunner, standing_sim
from quadrupedgpt.skills.speech import EspeakSpeaker, SilentSpeaker

MAX_JOINT_SPEED_RPS = 8.0


class Probe:
    """Records ground truth at every physics step: joint angles, base height/roll/pitch, the rear end of
    the base, foot-sphere bottoms, and the actuator forces MuJoCo applied."""

    def __init__(self, sim):
        self.sim, self.q, self.z, self.roll, self.pitch, self.rear, self.feet, self.force = sim, [], [], [], [], [], [], []

    def __call__(self, sim) -> None:
        d, b = sim.data, sim.base_id
        R = d.xmat[b].reshape(3, 3)
        self.q.append(d.qpos[sim._qadr].copy())
        self.z.append(d.xpos[b, 2])
        self.roll.append(np.arctan2(R[2, 1], R[2, 2]))
        self.pitch.append(-np.arcsin(R[2, 0]))
        self.rear.append((d.xpos[b] + R @ [-0.19, 0, 0])[2])
        self.feet.append(d.geom_xpos[sim.foot_geoms, 2] - 0.022)
        self.force.append(d.actuator_force.copy())

    def arrays(self):
        return {k: np.asarray(getattr(self, k)) for k in ("q", "z", "roll", "pitch", "rear", "feet", "force")}


def make_runner(**kw) -> tuple[SimSkillRunner, Probe]:
    sim = standing_sim()
    probe = Probe(sim)
    runner = SimSkillRunner(sim, SimSkillConfig(callback_hz=1.0 / sim.control_dt_s, **kw), on_step=probe)
    runner.hold(0.3)
    return runner, probe


def assert_physical(runner: SimSkillRunner, probe: Probe) -> None:
    """Applied torques within the motor limits, the controller never saturated, joints move smoothly."""
    a = probe.arrays()
    limits = runner.sim.model.actuator_ctrlrange[:, 1]
    assert np.all(np.abs(a["force"]) <= limits + 1e-9)
    assert runner.controller.peak_demand.max() < runner.sim.torque_limits.min()
    step_dq = np.abs(np.diff(a["q"], axis=0)).max() / runner.sim.control_dt_s
    assert step_dq < MAX_JOINT_SPEED_RPS, f"a joint moved {step_dq:.1f} rad/s between two physics steps"


def test_runner_implements_the_protocol():
    runner, _ = make_runner()
    assert isinstance(runner, SkillRunner)
    assert runner.posture() == Posture.STANDING


def test_sit_down_then_stand_up():
    runner, probe = make_runner()
    sit = runner.run("sit_down")
    a = probe.arrays()
    assert sit.ok, sit.reason
    assert a["pitch"][-1] < -0.35 and a["rear"][-1] < 0.18 and a["z"][-1] > 0.18   # nose up, rear low
    assert np.all(a["feet"][-1] < 0.005)                                          # all paws down
    assert sit.end_s > sit.start_s + 1.0 and sit.data["posture"] == "sitting"
    stand = runner.run("stand_up")
    a = probe.arrays()
    assert stand.ok, stand.reason
    assert a["z"][-1] > 0.27 and abs(a["pitch"][-1]) < 0.05 and abs(a["roll"][-1]) < 0.05
    assert_physical(runner, probe)


def test_squat_down_is_low_and_level():
    runner, probe = make_runner()
    res = runner.run("squat_down")
    a = probe.arrays()
    assert res.ok, res.reason
    assert a["z"][-1] < 0.17 and abs(a["pitch"][-1]) < 0.05 and abs(a["roll"][-1]) < 0.05
    assert runner.posture() == Posture.CROUCHING
    assert_physical(runner, probe)


@pytest.mark.parametrize("from_sitting", [False, True])
def test_lift_up_paw(from_sitting):
    runner, probe = make_runner()
    if from_sitting:
        assert runner.run("sit_down").ok
    n0 = len(probe.z)
    res = runner.run("lift_up_paw")
    feet = probe.arrays()["feet"][n0:]
    assert res.ok, res.reason
    assert feet[:, 1].max() > 0.09                      # the front-right paw went up
    assert feet[:, [0, 2, 3]].max() < 0.01              # the other three stayed on the ground
    assert feet[-1].max() < 0.005                       # and it came back down
    assert res.data["posture"] == ("sitting" if from_sitting else "standing")
    assert_physical(runner, probe)


def test_shake_body_rolls_back_and_forth():
    runner, probe = make_runner()
    n0 = len(probe.z)
    res = runner.run("shake_body")
    roll = probe.arrays()["roll"][n0:]
    assert res.ok, res.reason
    assert roll.max() > 0.15 and roll.min() < -0.15
    assert np.count_nonzero(np.diff(np.sign(roll[np.abs(roll) > 0.05])) != 0) >= 6
    assert runner.posture() == Posture.STANDING
    assert_physical(runner, probe)


def test_speaking_is_recorded_without_a_speech_engine():
    runner, _ = make_runner()
    runner.speaker = SilentSpeaker()
    res = runner.run("speaking", {"text": "  I found the blue clothes.  "})
    assert res.ok and res.data["speech"]["text"] == "I found the blue clothes."
    assert res.data["speech"]["wav_path"] is None and res.end_s - res.start_s == pytest.approx(2.0, abs=0.01)


@pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng is not installed")
def test_greet_waves_and_writes_a_wav(tmp_path):
    runner, probe = make_runner()
    runner.speaker = EspeakSpeaker(tmp_path)
    res = runner.run("greet")
    assert res.ok, res.reason
    assert probe.arrays()["feet"][:, 1].max() > 0.09
    speech = res.data["speech"]
    assert speech["text"] == "Hello!" and speech["engine"] == "espeak-ng"
    with wave.open(speech["wav_path"], "rb") as w:
        assert 0.3 < w.getnframes() / w.getframerate() < 3.0


def test_preconditions_are_clear_skill_errors():
    runner, _ = make_runner()
    assert runner.run("sit_down").ok
    with pytest.raises(SkillError, match=r"shake_body needs the robot standing, but it is sitting.*stand_up"):
        runner.run("shake_body")
    with pytest.raises(SkillError, match="squat_down needs the robot standing"):
        runner.run("squat_down")
    with pytest.raises(SkillError, match="did you mean"):
        runner.run("sit_dwon")
    with pytest.raises(SkillError, match="missing required argument 'text'"):
        runner.run("speaking", {})
    with pytest.raises(SkillError, match="navigate_to is not available.*register"):
        runner.run("navigate_to", {"instruction": "find the sofa"})


def test_a_motion_the_body_cannot_hold_is_measured_as_failed():
    """With joint gains far too weak to carry the robot, squat_down sags past the target and tips:
    the runner must say it failed (or fell), not report the command as done."""
    runner, _ = make_runner(gains=PostureGains(kp=(6.0, 6.0, 6.0), kd=(0.5, 0.5, 0.5)))
    res = runner.run("stand_up")
    assert not res.ok and ("not standing" in res.reason or "fell" in res.reason)


def test_a_shove_during_a_skill_is_reported_as_a_fall():
    """A 250 N sideways shove (an external force on the base in MuJoCo) tips the robot over its lifted
    paw; the skill ends early with ok=False and says it fell."""
    sim = standing_sim()

    def shove(s) -> None:
        s.data.xfrc_applied[s.base_id, :3] = [0.0, -250.0, 0.0] if 1.0 < s.data.time < 1.4 else 0.0

    runner = SimSkillRunner(sim, on_step=shove)
    res = runner.run("lift_up_paw")
    assert not res.ok and res.reason.startswith("fell")
    assert res.end_s < 2.0 and runner.posture() is None


def test_skills_follow_walking_with_the_mpc_controller():
    """The navigation layer walks with the MPC through ``drive``; the posture skills take over after."""
    from quadrupedgpt.behavior import BehaviorParams
    from quadrupedgpt.locomotion.controller import VelocityCommand
    from quadrupedgpt.locomotion.mpc_controller import MPCController

    runner, probe = make_runner()
    params, mpc = BehaviorParams(), MPCController()
    mpc.reset(runner.sim.state(), params)
    walk = runner.drive(lambda s: mpc.compute(s, VelocityCommand(vx=0.5), params), 1.5)
    runner.drive(lambda s: mpc.compute(s, VelocityCommand(), params), 0.5)
    assert walk.fell is None and probe.sim.data.qpos[0] > 0.4        # it walked forward
    assert runner.posture() == Posture.STANDING
    sit = runner.run("sit_down")
    assert sit.ok, sit.reason
    assert runner.run("stand_up").ok


def test_ground_height_comes_from_the_feet():
    """On a 0.12 m raised platform: with the ground wrongly fixed at z = 0 a real squat is measured as
    too high; with the default (the feet in contact) it is measured above the platform."""
    import mujoco

    from quadrupedgpt.robot.sim import SimGo2, go2_spec
    from quadrupedgpt.skills.poses import STAND, STAND_HEIGHT_M, pose_joints

    spec = go2_spec()
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[2, 2, 0.06], pos=[0, 0, 0.06])
    sim = SimGo2(spec.compile(), start_pos=(0.0, 0.0, 0.12))
    sim.reset(q=pose_joints(STAND, sim.joint_ranges), base_height_m=STAND_HEIGHT_M + 0.003)
    fixed = SimSkillRunner(sim, ground_z=0.0)
    fixed.hold(0.2)
    wrong = fixed.run("squat_down")
    assert not wrong.ok and "not crouching" in wrong.reason
    runner = SimSkillRunner(sim)
    assert runner.run("stand_up").ok
    res = runner.run("squat_down")
    assert res.ok, res.reason
    assert runner.ground_z == pytest.approx(0.12, abs=0.005)
    assert res.data["final"]["height_m"] == pytest.approx(sim.data.qpos[2] - 0.12, abs=0.005)
