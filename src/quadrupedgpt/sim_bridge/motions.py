"""What each sport request makes the simulated Go2 do.

Whole-body motions are the simulated skills' own (:data:`~quadrupedgpt.skills.sim_skills.SIM_SKILLS`),
run on the bridge's :class:`~quadrupedgpt.skills.sim_runner.SimSkillRunner`; ``Euler`` and ``Stretch``
are minimum-jerk moves through :mod:`~quadrupedgpt.skills.poses` postures. ``Move`` walks with the
project's :class:`~quadrupedgpt.locomotion.mpc_controller.MPCController` (see :mod:`.server`), ``Damp``
lets the motors go soft.

| request | motion | ``mode`` reported after it |
|---|---|---|
| StandUp, BalanceStand, RiseSit, RecoveryStand, StopMove | ``stand_up`` (self-righting first after a fall) | 1 balance stand |
| StandDown | ``squat_down`` (body 0.15 m: the robot's StandDown lies lower) | 5 lie down |
| Sit | ``sit_down`` | 10 sit |
| Hello | ``lift_up_paw`` (front-right paw) | 1 |
| Stretch | body back and down, nose down, then the stance | 1 |
| Euler(roll, pitch, yaw) | the stance turned by roll and pitch (yaw ignored), held | 2 pose |
| Damp | kp = 0, kd = :data:`DAMP_KD` on every joint | 7 damping |
"""

from __future__ import annotations

import numpy as np

from quadrupedgpt.robot.command import MotorCommand
from quadrupedgpt.robot.go2_dds import sport_api as api
from quadrupedgpt.skills import poses as P
from quadrupedgpt.skills.registry import SkillCall
from quadrupedgpt.skills.sim_runner import SimSkillRunner
from quadrupedgpt.skills.sim_skills import SIM_SKILLS

SKILL_OF = {"StandUp": "stand_up", "BalanceStand": "stand_up", "RiseSit": "stand_up",
            "RecoveryStand": "stand_up", "StopMove": "stand_up", "StandDown": "squat_down", "Sit": "sit_down",
            "Hello": "lift_up_paw"}
MODE_AFTER = {"StandDown": api.MODE_LIE_DOWN, "Sit": api.MODE_SIT, "Euler": api.MODE_POSE}
MOTIONS = frozenset(SKILL_OF) | {"Stretch", "Euler"}
STRETCH = P.STAND.shifted(height_m=0.24, x_m=-0.06, pitch_rad=0.25)
MAX_EULER_RAD = 0.4
DAMP_KD = 1.0            # N m s/rad on every joint in Damp: the legs fold slowly under the body's weight
DAMP = MotorCommand(q=0.0, dq=0.0, kp=0.0, kd=DAMP_KD, tau=0.0)


def run_motion(runner: SimSkillRunner, name: str, xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> bool:
    """Carry out the sport motion ``name`` (one of :data:`MOTIONS`) on ``runner``; True when its
    measured outcome is the intended one."""
    runner.update_ground()
    if name in SKILL_OF:
        skill = SKILL_OF[name]
        return SIM_SKILLS[skill](runner, SkillCall(name=skill)).ok
    if name == "Stretch":
        log = runner.move_through([STRETCH, P.STAND], [1.2, 1.0])
    else:
        roll, pitch = (float(np.clip(v, -MAX_EULER_RAD, MAX_EULER_RAD)) for v in xyz[:2])
        log = runner.move_through([P.STAND.shifted(roll_rad=roll, pitch_rad=pitch)], [0.25], settle_s=0.0)
    return log.fell is None
