"""Self-righting of the simulated Go2 after a fall: the simulation's counterpart of ``RecoveryStand``.

The robot's side is read from the base orientation alone: roll = atan2(R₂₁, R₂₂), the rotation about
the body's long axis. A robot on its back (|roll| beyond ``back_roll_rad``) first flips onto a side
(:data:`OFF_THE_BACK`); on a side (or propped on its legs) it rolls onto its belly (:data:`ROLL_OVER`):
legs tucked, then the lower legs swung under the body and pushed out while the upper legs swing over.
Belly-down (|roll| below ``belly_roll_rad``) it folds into the crouch and stands up through the
existing poses (:data:`~quadrupedgpt.skills.poses.SQUAT`, :data:`~quadrupedgpt.skills.poses.STAND`).

Every move is a minimum-jerk joint trajectory tracked by the runner's posture controller (PD + gravity
compensation, torques clipped to the motor limits); nothing is written into the joints or the base. The
moves run with the runner's fall check off (they start tilted and pass through large tilts), so the
loop bounds itself: at most ``max_moves`` righting moves and ``timeout_s`` of robot time, and it says
which limit stopped it. The keyframes were found by a seeded search in this simulator and checked
from drops onto either side and the back (``tests/test_skills_recovery.py``); stills of two
recoveries are in ``docs/img/recovery.png`` (:mod:`.recovery_pictures`).

A robot resting on its nose or tail (pitch, little roll) goes straight to the crouch and stand.

Known limits: the moves saturate some motors for a moment (the PD demand exceeds the limit, the
applied torque is clipped to it); only flat ground was tried.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadrupedgpt.robot.base import LEGS
from quadrupedgpt.skills import poses as P
from quadrupedgpt.skills.measure import BodyMeasure, is_standing
from quadrupedgpt.skills.runner import Outcome
from quadrupedgpt.skills.sim_runner import MotionLog, SimSkillRunner

LegAngles = tuple[float, float, float]   # hip, thigh, calf (rad)


@dataclass(frozen=True)
class RightingMove:
    """Keyframes for the legs on the lower and the upper side, written for the robot lying on its
    right side (roll > 0); for the left side the hips are mirrored (negated)."""

    name: str
    keyframes: tuple[tuple[LegAngles, LegAngles], ...]
    durations_s: tuple[float, ...]

    def joints(self, side: float) -> list[np.ndarray]:
        """(12,) joint targets per keyframe; ``side`` +1: right side down (roll > 0), −1: left side."""
        out = []
        for lower, upper in self.keyframes:
            q = np.empty(12)
            for i, leg in enumerate(LEGS):
                is_lower = (leg[1] == "R") == (side > 0)
                hip, thigh, calf = lower if is_lower else upper
                q[3 * i:3 * i + 3] = (hip * side, thigh, calf)
            out.append(q)
        return out


# side -> belly: legs folded, lower legs swung under the body, then pushed out while the upper legs swing over
ROLL_OVER = RightingMove("roll_over", keyframes=(
    ((-0.05, 1.98, -1.92), (-0.40, 1.81, -1.63)),
    ((-0.67, 2.99, -2.37), (-0.39, 2.14, -2.59)),
    ((0.74, 2.76, -2.03), (0.64, 1.57, -2.08))), durations_s=(0.79, 0.54, 0.53))
# back -> belly (or a side): lower legs reach over the back and push, upper legs fold, then both swing across
OFF_THE_BACK = RightingMove("off_the_back", keyframes=(
    ((-0.79, 2.30, -1.50), (0.23, 3.16, -2.16)),
    ((0.99, 2.82, -1.17), (0.78, 2.33, -2.10))), durations_s=(0.59, 0.68))


@dataclass(frozen=True)
class RecoveryConfig:
    """Where the body counts as on its back / belly-down (rad), and the loop's limits."""

    back_roll_rad: float = 2.3
    belly_roll_rad: float = 0.45   # |roll| below: belly-down; above it, in no posture: needs righting
    nose_pitch_rad: float = 0.3    # |pitch| above it, in no posture: on the nose or tail, crouch first
    max_moves: int = 4
    max_stand_tries: int = 2
    timeout_s: float = 15.0
    crouch_s: float = 1.5
    rise_s: float = 1.0
    settle_s: float = 0.3


def needs_recovery(r: SimSkillRunner, cfg: RecoveryConfig = RecoveryConfig()) -> bool:
    """True when the body is tilted beyond the runner's fall threshold, or, in no posture, rolled onto
    its legs (|roll| above ``belly_roll_rad``) or resting on its nose or tail (|pitch| above
    ``nose_pitch_rad``): a plain stand would not get it up."""
    m = r.measure()
    if m.tilt_rad > r.config.fall_tilt_rad:
        return True
    tipped = abs(m.roll_rad) > cfg.belly_roll_rad or abs(m.pitch_rad) > cfg.nose_pitch_rad
    return tipped and r.posture() is None


def _side(m: BodyMeasure) -> float:
    return 1.0 if m.roll_rad >= 0.0 else -1.0


def _summary(moves: list[dict[str, object]], logs: list[MotionLog], t0: float,
             r: SimSkillRunner) -> dict[str, object]:
    """The outcome's data: the moves made, the time taken, peak torque demand and joint speed."""
    return {"recovery_moves": moves, "recovery_s": round(r.sim.time_s - t0, 3),
            "peak_torque_ratio": round(max((lg.peak_torque_ratio for lg in logs), default=0.0), 3),
            "max_joint_speed_rps": round(max((lg.max_joint_speed_rps for lg in logs), default=0.0), 3)}


def recover(r: SimSkillRunner, cfg: RecoveryConfig = RecoveryConfig()) -> tuple[Outcome, BodyMeasure]:
    """Right the robot and stand it up. Returns the outcome (``ok`` when it ended standing, by the
    runner's posture thresholds; the caller applies its own stricter check) and the final measurement."""
    t0 = r.sim.time_s
    if r.senses is not None:          # the estimate restarts once the robot is on its feet
        r.senses.mark_down("stand_up rights the robot")
    moves: list[dict[str, object]] = []
    logs: list[MotionLog] = []
    stands = 0
    while True:
        m = r.measure()
        elapsed = r.sim.time_s - t0
        if elapsed > cfg.timeout_s:
            return Outcome(False, f"recovery timed out after {elapsed:.1f} s (roll {m.roll_rad:.2f} rad)",
                           _summary(moves, logs, t0, r)), m
        if abs(m.roll_rad) < cfg.belly_roll_rad:
            if stands >= cfg.max_stand_tries:
                return Outcome(False, f"recovery: {stands} stands from the belly failed (height "
                               f"{m.height_m:.3f} m, roll {m.roll_rad:.2f}, pitch {m.pitch_rad:.2f} rad)",
                               _summary(moves, logs, t0, r)), m
            stands += 1
            # no fall check: it may start pitched beyond the fall tilt (on the nose); the end is measured
            log = r.move_through([P.SQUAT, P.STAND], [cfg.crouch_s, cfg.rise_s], falls=False)
            logs.append(log)
            moves.append({"move": "crouch_stand", "t_s": round(r.sim.time_s - t0, 3),
                          "peak_torque_ratio": round(log.peak_torque_ratio, 3)})
            r.update_ground()   # lying, a foot may have rested on the robot itself
            end = r.measure()
            if is_standing(end, r.config.thresholds):
                return Outcome(True, "", _summary(moves, logs, t0, r)), end
            continue
        if sum(1 for mv in moves if mv["move"] != "crouch_stand") >= cfg.max_moves:
            return Outcome(False, f"recovery: still rolled {m.roll_rad:.2f} rad "
                           f"after {cfg.max_moves} righting moves", _summary(moves, logs, t0, r)), m
        move = OFF_THE_BACK if abs(m.roll_rad) > cfg.back_roll_rad else ROLL_OVER
        log = r.move_through(move.joints(_side(m)), list(move.durations_s), settle_s=cfg.settle_s, falls=False)
        logs.append(log)
        after = r.measure()
        moves.append({"move": move.name, "from_roll_rad": round(m.roll_rad, 3),
                      "to_roll_rad": round(after.roll_rad, 3), "t_s": round(r.sim.time_s - t0, 3),
                      "peak_torque_ratio": round(log.peak_torque_ratio, 3)})
