"""Smooth joint-space motions: minimum-jerk keyframe trajectories and a posture controller.

A :class:`JointTrajectory` passes through keyframes ``q_0 … q_n`` (12 joint angles each, JOINT_NAMES
order) with segment durations ``T_k``. Inside a segment, with ``s = t / T`` in [0, 1],

    q(t)  = q_a + (q_b − q_a) (10 s³ − 15 s⁴ + 6 s⁵)
    q̇(t)  = (q_b − q_a) (30 s² − 60 s³ + 30 s⁴) / T

the minimum-jerk profile: zero velocity and acceleration at every keyframe, so a motion that starts
from the measured joint angles never jumps. :class:`PostureController` tracks the trajectory with
joint PD plus the model's gravity/Coriolis torques, ``τ = K_p (q* − q) + K_d (q̇* − q̇) + τ_bias``,
clipped to the motor limits, handed to the motor drivers as a :class:`MotorCommand` (they close the PD
loop). It implements the locomotion
:class:`~quadrupedgpt.locomotion.controller.Controller` protocol (the velocity command is ignored).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.errors import SkillError
from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.robot.base import RobotState
from quadrupedgpt.robot.command import MotorCommand


def min_jerk(s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Position and d/ds of the minimum-jerk blend at ``s`` in [0, 1] (clipped)."""
    s = np.clip(s, 0.0, 1.0)
    return 10 * s**3 - 15 * s**4 + 6 * s**5, 30 * s**2 - 60 * s**3 + 30 * s**4


@dataclass(frozen=True)
class JointTrajectory:
    """Keyframes (n+1, 12) and segment durations (n,) in seconds; holds the last keyframe afterwards."""

    keyframes: np.ndarray
    durations_s: np.ndarray

    def __post_init__(self) -> None:
        kf = np.atleast_2d(np.asarray(self.keyframes, dtype=float))
        dur = np.atleast_1d(np.asarray(self.durations_s, dtype=float))
        if kf.ndim != 2 or kf.shape[1] != 12 or not np.all(np.isfinite(kf)):
            raise SkillError(f"keyframes must be finite (n, 12) joint angles, got shape {kf.shape}")
        if dur.shape != (kf.shape[0] - 1,) or np.any(dur <= 0) or not np.all(np.isfinite(dur)):
            raise SkillError(f"need {kf.shape[0] - 1} positive segment durations, got {dur.tolist()}")
        object.__setattr__(self, "keyframes", kf)
        object.__setattr__(self, "durations_s", dur)

    @classmethod
    def through(cls, start: np.ndarray, targets: list[np.ndarray], durations_s: list[float]) -> JointTrajectory:
        """From ``start`` (the measured joints) through ``targets``."""
        return cls(np.vstack([np.asarray(start, dtype=float), *targets]), np.asarray(durations_s, dtype=float))

    @property
    def duration_s(self) -> float:
        return float(self.durations_s.sum())

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Joint angles and velocities (rad, rad/s) at ``t`` seconds from the start."""
        if t >= self.duration_s:
            return self.keyframes[-1].copy(), np.zeros(12)
        t = max(t, 0.0)
        ends = np.cumsum(self.durations_s)
        k = int(np.searchsorted(ends, t, side="right"))
        t0 = ends[k] - self.durations_s[k]
        T = self.durations_s[k]
        b, db = min_jerk((t - t0) / T)
        qa, qb = self.keyframes[k], self.keyframes[k + 1]
        return qa + (qb - qa) * b, (qb - qa) * db / T

    def max_speed(self) -> float:
        """Peak joint speed (rad/s) of the trajectory: 1.875 |Δq| / T per segment (at s = 1/2)."""
        dq = np.abs(np.diff(self.keyframes, axis=0)).max(axis=1)
        return float((1.875 * dq / self.durations_s).max())


@dataclass(frozen=True)
class PostureGains:
    """Joint PD gains (N m/rad, N m s/rad) per joint kind: hip, thigh, calf."""

    kp: tuple[float, float, float] = (250.0, 250.0, 350.0)
    kd: tuple[float, float, float] = (3.0, 3.0, 4.5)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return np.tile(self.kp, 4), np.tile(self.kd, 4)


@dataclass
class PostureController:
    """Tracks a :class:`JointTrajectory` with PD + gravity compensation (see the module docstring)."""

    torque_limits: np.ndarray
    gains: PostureGains = field(default_factory=PostureGains)
    trajectory: JointTrajectory | None = None
    t0_s: float = 0.0
    last_tau: np.ndarray = field(default_factory=lambda: np.zeros(12))
    peak_demand: np.ndarray = field(default_factory=lambda: np.zeros(12))

    def follow(self, trajectory: JointTrajectory, t0_s: float) -> None:
        """Start ``trajectory`` at robot time ``t0_s``."""
        self.trajectory, self.t0_s = trajectory, t0_s

    def hold(self, q: np.ndarray, t0_s: float) -> None:
        """Hold the joint angles ``q`` from ``t0_s`` on."""
        q = np.asarray(q, dtype=float)
        self.follow(JointTrajectory(np.vstack([q, q]), np.array([1e-3])), t0_s)

    def target(self, time_s: float) -> tuple[np.ndarray, np.ndarray]:
        if self.trajectory is None:
            raise SkillError("PostureController has no trajectory; call follow() or hold() first")
        return self.trajectory.sample(time_s - self.t0_s)

    # -- Controller protocol ---------------------------------------------------------------------
    def reset(self, state: RobotState, params: BehaviorParams | None = None) -> None:
        self.hold(state.q, state.time_s)
        self.peak_demand = np.zeros(12)

    def compute(self, state: RobotState, command: VelocityCommand | None = None,
                params: BehaviorParams | None = None) -> MotorCommand:
        """The motor command: set-points q*, q̇*, the gains, the gravity/Coriolis feed-forward (the
        drivers close the PD loop); ``last_tau`` is the torque it asks for now, clipped."""
        q_des, dq_des = self.target(state.time_s)
        kp, kd = self.gains.arrays()
        out = MotorCommand(q=q_des, dq=dq_des, kp=kp, kd=kd, tau=state.joint_bias)
        tau = out.torque(state.q, state.dq)
        self.peak_demand = np.maximum(self.peak_demand, np.abs(tau))
        self.last_tau = np.clip(tau, -self.torque_limits, self.torque_limits)
        return out

    def desired_contact(self) -> np.ndarray:
        return np.ones(4)
