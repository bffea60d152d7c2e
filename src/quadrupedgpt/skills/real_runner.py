"""Skills on a real Go2: :class:`RealSkillRunner` maps each skill to sport-client calls and measures the
outcome from ``rt/sportmodestate`` (body height, IMU attitude, feet in the body frame).

| skill | sport client calls | success, measured |
|---|---|---|
| sit_down | ``Sit`` | pitch ≤ −0.15 rad (nose up) |
| stand_up | from sitting ``RiseSit``; lying ``StandUp`` + ``BalanceStand``; unknown ``RecoveryStand``; standing ``BalanceStand`` | body height ≥ 0.22 m, level |
| squat_down | ``StandDown`` | body height ≤ 0.16 m |
| lift_up_paw | ``Hello`` | a front foot ≥ 0.04 m above the rear feet (body frame) |
| shake_body | ``BalanceStand``, ``Euler(±0.25, 0, 0)`` × 8, ``Euler(0, 0, 0)`` | roll amplitude ≥ 0.08 rad, level again |
| greet | ``Hello``, then speaking("Hello!") | as lift_up_paw |
| speaking | none: a WAV on this computer (espeak-ng) and the record | always |

The thresholds are first guesses for hardware that was not available here (see docs/real_robot.md);
they live in :class:`RealSkillConfig`. A safety stop during a skill raises
:class:`~quadrupedgpt.errors.RobotError` (the robot is damped; nothing more should run).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from quadrupedgpt.errors import RobotError
from quadrupedgpt.robot.go2_real import RealGo2
from quadrupedgpt.robot.sport_state import SportState
from quadrupedgpt.skills.measure import oscillation_amplitude
from quadrupedgpt.skills.registry import Posture, SkillCall
from quadrupedgpt.skills.runner import Outcome, SkillResult, prepare
from quadrupedgpt.skills.speech import SilentSpeaker, Speaker

RealSkill = Callable[["RealSkillRunner", SkillCall], Outcome]


@dataclass(frozen=True)
class RealSkillConfig:
    """How long each motion is watched (s) and what counts as success (m, rad)."""

    motion_s: float = 3.0
    hello_s: float = 4.0
    poll_s: float = 0.05
    shake_roll_rad: float = 0.25
    shake_half_period_s: float = 0.25
    shake_half_cycles: int = 8
    shake_settle_s: float = 0.5
    stand_min_height_m: float = 0.22
    level_tol_rad: float = 0.15
    sit_max_pitch_rad: float = -0.15
    lie_max_height_m: float = 0.16
    paw_min_rise_m: float = 0.04
    shake_min_amplitude_rad: float = 0.08


class RealSkillRunner:
    """Runs skills on a :class:`RealGo2`; ``sleep`` is injectable for tests."""

    def __init__(self, robot: RealGo2, config: RealSkillConfig = RealSkillConfig(),
                 speaker: Speaker | None = None, sleep: Callable[[float], None] = time.sleep,
                 skills: dict[str, RealSkill] | None = None):
        self.robot, self.config, self.sleep = robot, config, sleep
        self.speaker = speaker if speaker is not None else SilentSpeaker()
        self.skills: dict[str, RealSkill] = dict(REAL_SKILLS if skills is None else skills)

    def register(self, name: str, skill: RealSkill) -> None:
        """Add or replace a skill (e.g. ``navigate_to`` from the navigation layer)."""
        self.skills[name] = skill

    def posture(self) -> Posture | None:
        return self.classify(self.robot.sport_state())

    def classify(self, s: SportState) -> Posture | None:
        c = self.config
        roll, pitch, _ = s.rpy
        level = abs(roll) < c.level_tol_rad and abs(pitch) < c.level_tol_rad
        if s.body_height_m >= c.stand_min_height_m and level:
            return Posture.STANDING
        if pitch <= c.sit_max_pitch_rad and abs(roll) < c.level_tol_rad:
            return Posture.SITTING
        if s.body_height_m <= c.lie_max_height_m and level:
            return Posture.CROUCHING
        return None

    def run(self, skill_name: str, args: dict[str, Any] | None = None) -> SkillResult:
        call = prepare(skill_name, args, self.posture(), set(self.skills))
        start = self.robot.time_s
        outcome = self.skills[call.name](self, call)
        s = self.robot.sport_state()
        posture = self.classify(s)
        data = {**outcome.data, "posture": posture.value if posture else None,
                "final": {"body_height_m": round(s.body_height_m, 4),
                          "rpy_rad": [round(float(v), 4) for v in s.rpy], "mode": s.mode}}
        return SkillResult(outcome.ok, outcome.reason, start, self.robot.time_s, data, call.name, dict(call.args))

    def watch(self, duration_s: float) -> list[SportState]:
        """Sample the state every ``poll_s`` for ``duration_s``; RobotError on a safety stop."""
        samples: list[SportState] = []
        end = self.robot.time_s + duration_s
        while self.robot.time_s < end:
            self.sleep(self.config.poll_s)
            if not self.robot.check_watchdog():
                raise RobotError(f"skill aborted: {self.robot.fault}")
            samples.append(self.robot.sport_state())
        return samples

    def expect(self, posture: Posture, what: str) -> Outcome:
        got = self.posture()
        if got == posture:
            return Outcome(True)
        return Outcome(False, f"{what}: the robot is {got.value if got else 'in no known posture'}, "
                       f"not {posture.value}")


def sit_down(r: RealSkillRunner, call: SkillCall) -> Outcome:
    r.robot.motion("Sit")
    r.watch(r.config.motion_s)
    return r.expect(Posture.SITTING, "after Sit")


STAND_CALLS: dict[Posture | None, tuple[str, ...]] = {
    Posture.SITTING: ("RiseSit",), Posture.CROUCHING: ("StandUp", "BalanceStand"),
    Posture.STANDING: ("BalanceStand",), None: ("RecoveryStand",)}


def stand_up(r: RealSkillRunner, call: SkillCall) -> Outcome:
    calls = STAND_CALLS[r.posture()]
    for name in calls:
        r.robot.motion(name)
        r.watch(r.config.motion_s)
    out = r.expect(Posture.STANDING, f"after {' + '.join(calls)}")
    return Outcome(out.ok, out.reason, {"calls": list(calls)})


def squat_down(r: RealSkillRunner, call: SkillCall) -> Outcome:
    r.robot.motion("StandDown")
    r.watch(r.config.motion_s)
    return r.expect(Posture.CROUCHING, "after StandDown")


def lift_up_paw(r: RealSkillRunner, call: SkillCall) -> Outcome:
    r.robot.motion("Hello")
    samples = r.watch(r.config.hello_s)
    rise = max((float(s.feet_body[:2, 2].max() - s.feet_body[2:, 2].mean()) for s in samples), default=0.0)
    data = {"paw_rise_m": round(rise, 4)}
    if rise < r.config.paw_min_rise_m:
        return Outcome(False, f"no paw went up during Hello (highest {rise:.3f} m above the rear feet)", data)
    return Outcome(True, "", data)


def shake_body(r: RealSkillRunner, call: SkillCall) -> Outcome:
    c = r.config
    r.robot.motion("BalanceStand")
    rolls: list[float] = []
    for k in range(c.shake_half_cycles):
        r.robot.euler(c.shake_roll_rad * (1 if k % 2 == 0 else -1), 0.0, 0.0)
        rolls += [float(s.rpy[0]) for s in r.watch(c.shake_half_period_s)]
    r.robot.euler(0.0, 0.0, 0.0)
    r.watch(c.shake_settle_s)
    amp = oscillation_amplitude(np.asarray(rolls))
    data = {"roll_amplitude_rad": round(amp, 4)}
    if amp < c.shake_min_amplitude_rad:
        return Outcome(False, f"weak shake: roll amplitude {amp:.3f} rad", data)
    out = r.expect(Posture.STANDING, "after the shake")
    return Outcome(out.ok, out.reason, data)


def speaking(r: RealSkillRunner, call: SkillCall) -> Outcome:
    return Outcome(True, "", {"speech": r.speaker.say(call.args["text"]).as_dict()})


def greet(r: RealSkillRunner, call: SkillCall) -> Outcome:
    paw = lift_up_paw(r, call)
    said = speaking(r, SkillCall(name="speaking", args={"text": "Hello!"}))
    return Outcome(paw.ok, paw.reason, {**paw.data, **said.data})


REAL_SKILLS: dict[str, RealSkill] = {
    "sit_down": sit_down, "stand_up": stand_up, "squat_down": squat_down, "lift_up_paw": lift_up_paw,
    "shake_body": shake_body, "speaking": speaking, "greet": greet,
}
