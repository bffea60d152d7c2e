"""Whole-body postures of the Go2 as joint angles, from a base pose and where the feet stand.

A :class:`BodyPose` is given in the *stance frame*: the ground frame under the standing robot (origin on
the ground below the base, x forward, y left, z up). The feet default to the standing footprint (each
foot under its hip, 0.284 m apart sideways); a foot may be moved (``foot_offsets_m``) or lifted.
:func:`pose_joints` solves the closed-form leg IK for every foot:

    p_leg = Rᵀ (p_foot + r ẑ − p_base) − hip_offset,    R = R_z(0) R_y(pitch) R_x(roll)

with r the foot radius (the IK places the foot centre). Pitch follows the project's convention:
positive is nose down, so a sitting dog has negative pitch.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.errors import SkillError
from quadrupedgpt.robot import go2
from quadrupedgpt.robot.base import LEGS
from quadrupedgpt.robot.placement import STANCE_WIDTH_M, STAND_HEIGHT_M

FOOTPRINT = np.column_stack([go2.HIP_OFFSETS[:, 0], go2.LEG_SIDE * STANCE_WIDTH_M / 2, np.zeros(4)])


def rotation(roll: float, pitch: float) -> np.ndarray:
    """R_y(pitch) R_x(roll): base frame to stance frame."""
    cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    return ry @ rx


@dataclass(frozen=True)
class BodyPose:
    """Base position (m, stance frame) and roll/pitch (rad); per-foot offsets (4, 3) from the footprint."""

    height_m: float = STAND_HEIGHT_M
    x_m: float = 0.0
    y_m: float = 0.0
    roll_rad: float = 0.0
    pitch_rad: float = 0.0
    foot_offsets_m: tuple[tuple[float, float, float], ...] = field(default=((0.0, 0.0, 0.0),) * 4)

    def feet(self) -> np.ndarray:
        """(4, 3) foot contact points (bottom of the foot sphere) in the stance frame."""
        return FOOTPRINT + np.asarray(self.foot_offsets_m, dtype=float)

    def with_foot(self, leg: str, offset_m: tuple[float, float, float]) -> BodyPose:
        """This pose with one foot (FL, FR, RL or RR) moved by ``offset_m``."""
        if leg not in LEGS:
            raise SkillError(f"unknown leg {leg!r}; allowed: {', '.join(LEGS)}")
        offs = list(self.foot_offsets_m)
        offs[LEGS.index(leg)] = tuple(float(v) for v in offset_m)
        return BodyPose(self.height_m, self.x_m, self.y_m, self.roll_rad, self.pitch_rad, tuple(offs))

    def shifted(self, **changes: float) -> BodyPose:
        """A copy with some of height_m, x_m, y_m, roll_rad, pitch_rad changed."""
        values = {k: getattr(self, k) for k in ("height_m", "x_m", "y_m", "roll_rad", "pitch_rad")}
        unknown = set(changes) - set(values)
        if unknown:
            raise SkillError(f"BodyPose has no field(s) {sorted(unknown)}")
        values.update(changes)
        return BodyPose(**values, foot_offsets_m=self.foot_offsets_m)


def foot_in_leg_frames(pose: BodyPose) -> np.ndarray:
    """(4, 3) foot-centre targets in each leg's hip frame (the input of :func:`go2.leg_ik`)."""
    R = rotation(pose.roll_rad, pose.pitch_rad)
    base = np.array([pose.x_m, pose.y_m, pose.height_m])
    centres = pose.feet() + np.array([0.0, 0.0, go2.FOOT_RADIUS_M])
    return (centres - base) @ R - go2.HIP_OFFSETS     # row-wise Rᵀ (p − base)


def pose_joints(pose: BodyPose, joint_ranges: np.ndarray | None = None) -> np.ndarray:
    """(12,) joint angles (JOINT_NAMES order) for ``pose``. With ``joint_ranges`` (12, 2), a pose that
    needs a joint beyond its range raises :class:`SkillError`."""
    targets = foot_in_leg_frames(pose)
    reach = go2.THIGH_LENGTH_M + go2.CALF_LENGTH_M
    q = np.empty(12)
    for i, leg in enumerate(LEGS):
        sagittal = np.sqrt(max(np.sum(targets[i] ** 2) - go2.THIGH_OFFSET_M ** 2, 0.0))
        if sagittal > reach - 1e-3:
            raise SkillError(f"pose out of reach: {leg} foot {sagittal:.3f} m from its hip (max {reach:.3f})")
        q[3 * i:3 * i + 3] = go2.leg_ik(i, targets[i])
    if joint_ranges is not None:
        lo, hi = joint_ranges[:, 0], joint_ranges[:, 1]
        bad = np.where((q < lo) | (q > hi))[0]
        if bad.size:
            raise SkillError(f"pose needs joints {bad.tolist()} beyond their ranges: {np.round(q[bad], 3).tolist()}")
    return q


# The named postures the built-in skills move through.
STAND = BodyPose()
SQUAT = BodyPose(height_m=0.15)
# sitting: rear hips low, front legs straight, nose up; rear feet stay where they stood
SIT = BodyPose(height_m=0.23, x_m=-0.03, pitch_rad=-0.45)
# three-leg stance for a paw: body back and to the left (over FL, RL, RR), a little nose up
PAW_SHIFT = BodyPose(height_m=0.28, x_m=-0.05, y_m=0.065, roll_rad=-0.06, pitch_rad=-0.08)
PAW_UP = PAW_SHIFT.with_foot("FR", (0.10, 0.0, 0.16))
PAW_WAVE = PAW_SHIFT.with_foot("FR", (0.13, 0.0, 0.11))
# the same from sitting: weight onto FL and the hind legs
SIT_PAW_SHIFT = SIT.shifted(y_m=0.04)
SIT_PAW_UP = SIT_PAW_SHIFT.with_foot("FR", (0.08, 0.0, 0.15))
SIT_PAW_WAVE = SIT_PAW_SHIFT.with_foot("FR", (0.11, 0.0, 0.10))
# shaking: the body rolls from side to side over planted feet
SHAKE_BASE = STAND.shifted(height_m=0.28)
SHAKE_ROLL_RAD = 0.25
