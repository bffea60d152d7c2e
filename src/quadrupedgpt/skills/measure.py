"""What a skill measures on the robot: body height, tilt, the rear of the base, paw heights, posture.

Heights are above the ground under the robot (``ground_z``). Pitch is positive nose down (the project's
convention), so a sitting Go2 has negative pitch. :func:`classify_posture` names the posture from these
numbers alone, so the skill runner checks preconditions and outcomes against the body, not against
what it last asked for.

"Level" is judged against the ground under the feet: the plane through the feet in contact (three or
more; horizontal otherwise), whose slope is ``support_roll_rad`` / ``support_pitch_rad`` in the body's
heading frame. A robot standing with its front feet up on a step is level on its support, pitched
against gravity; a support steeper than ``PostureThresholds.max_support_slope_rad`` is never level.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from quadrupedgpt.robot import go2
from quadrupedgpt.robot.base import RobotState
from quadrupedgpt.skills.registry import Posture

BASE_HALF_LENGTH_M = 0.19


@dataclass(frozen=True)
class PostureThresholds:
    """Limits that name a posture (m, rad)."""

    stand_min_height_m: float = 0.24
    level_max_tilt_rad: float = 0.15
    sit_max_pitch_rad: float = -0.25      # nose up by at least this much
    sit_max_rear_height_m: float = 0.20   # the rear end of the base, above the ground
    crouch_max_height_m: float = 0.20
    fallen_tilt_rad: float = 1.0
    max_support_slope_rad: float = 0.4


@dataclass(frozen=True)
class BodyMeasure:
    """One measurement of the body: height_m (base origin above the ground), roll/pitch (rad), the
    height of the rear and front ends of the base, and each foot's bottom above the ground (FL, FR, RL, RR)."""

    time_s: float
    height_m: float
    roll_rad: float
    pitch_rad: float
    rear_height_m: float
    front_height_m: float
    foot_heights_m: np.ndarray
    tilt_rad: float
    support_feet_xyz: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))   # feet in contact, world
    yaw_rad: float = 0.0

    @classmethod
    def of(cls, state: RobotState, ground_z: float = 0.0) -> BodyMeasure:
        R = state.base_rot
        rear = state.base_pos + R @ np.array([-BASE_HALF_LENGTH_M, 0.0, 0.0])
        front = state.base_pos + R @ np.array([BASE_HALF_LENGTH_M, 0.0, 0.0])
        roll, pitch, yaw = state.rpy
        return cls(time_s=float(state.time_s), height_m=float(state.base_pos[2] - ground_z),
                   roll_rad=float(roll), pitch_rad=float(pitch),
                   rear_height_m=float(rear[2] - ground_z), front_height_m=float(front[2] - ground_z),
                   foot_heights_m=state.foot_pos[:, 2] - go2.FOOT_RADIUS_M - ground_z,
                   tilt_rad=float(np.arccos(np.clip(R[2, 2], -1.0, 1.0))),
                   support_feet_xyz=state.foot_pos[state.foot_contact], yaw_rad=float(yaw))

    def as_dict(self) -> dict[str, float | list[float]]:
        return {"height_m": round(self.height_m, 4), "roll_rad": round(self.roll_rad, 4),
                "pitch_rad": round(self.pitch_rad, 4), "rear_height_m": round(self.rear_height_m, 4),
                "front_height_m": round(self.front_height_m, 4),
                "foot_heights_m": [round(float(h), 4) for h in self.foot_heights_m],
                "support_roll_rad": round(self.support_roll_rad, 4),
                "support_pitch_rad": round(self.support_pitch_rad, 4)}

    # the support plane is fitted only when asked for: the skill runner measures every physics step,
    # and only the posture checks read it
    @cached_property
    def _support(self) -> tuple[float, float]:
        return support_slope(self.support_feet_xyz, self.yaw_rad)

    @property
    def support_roll_rad(self) -> float:
        return self._support[0]

    @property
    def support_pitch_rad(self) -> float:
        return self._support[1]

    @property
    def tilt_on_support_rad(self) -> float:
        """The larger of roll and pitch against the support plane."""
        return max(abs(self.roll_rad - self.support_roll_rad), abs(self.pitch_rad - self.support_pitch_rad))

    @property
    def support_steepness_rad(self) -> float:
        """The larger of the support plane's roll and pitch."""
        return max(abs(self.support_roll_rad), abs(self.support_pitch_rad))


def support_slope(feet_xyz: np.ndarray, yaw: float) -> tuple[float, float]:
    """(roll, pitch) a body heading ``yaw`` would have lying parallel to the plane through ``feet_xyz``
    (world frame, k x 3): roll positive with the left side up, pitch positive nose down. Fewer than
    three feet, or feet on a line, give (0, 0)."""
    p = np.asarray(feet_xyz, dtype=float).reshape(-1, 3)
    if len(p) < 3:
        return 0.0, 0.0
    c, s = np.cos(yaw), np.sin(yaw)
    fwd = p[:, 0] * c + p[:, 1] * s            # along the heading
    left = -p[:, 0] * s + p[:, 1] * c          # to its left
    a = np.column_stack([np.ones(len(p)), fwd, left])
    if np.linalg.matrix_rank(a) < 3:
        return 0.0, 0.0
    _, dz_fwd, dz_left = np.linalg.lstsq(a, p[:, 2], rcond=None)[0]
    return float(np.arctan(dz_left)), float(-np.arctan(dz_fwd))


def is_level(m: BodyMeasure, th: PostureThresholds = PostureThresholds()) -> bool:
    """Level on its support (see the module's docstring)."""
    return m.tilt_on_support_rad < th.level_max_tilt_rad and m.support_steepness_rad <= th.max_support_slope_rad


def is_standing(m: BodyMeasure, th: PostureThresholds = PostureThresholds()) -> bool:
    return m.height_m >= th.stand_min_height_m and is_level(m, th)


def is_sitting(m: BodyMeasure, th: PostureThresholds = PostureThresholds()) -> bool:
    return m.pitch_rad <= th.sit_max_pitch_rad and m.rear_height_m <= th.sit_max_rear_height_m \
        and m.tilt_rad < th.fallen_tilt_rad


def is_crouching(m: BodyMeasure, th: PostureThresholds = PostureThresholds()) -> bool:
    return m.height_m < th.crouch_max_height_m and is_level(m, th)


def classify_posture(m: BodyMeasure, th: PostureThresholds = PostureThresholds()) -> Posture | None:
    """The posture the body is in, or None (fallen, or between postures)."""
    if is_standing(m, th):
        return Posture.STANDING
    if is_sitting(m, th):
        return Posture.SITTING
    if is_crouching(m, th):
        return Posture.CROUCHING
    return None


def oscillation_amplitude(values: np.ndarray) -> float:
    """Half the peak-to-peak range of a signal after removing its mean (rad for a roll series)."""
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return 0.0
    v = v - v.mean()
    return float((v.max() - v.min()) / 2)


def zero_crossings(values: np.ndarray) -> int:
    """How often a mean-removed signal changes sign (two per full oscillation)."""
    v = np.asarray(values, dtype=float)
    if v.size < 2:
        return 0
    s = np.sign(v - v.mean())
    s = s[s != 0]
    return int(np.count_nonzero(np.diff(s)))
