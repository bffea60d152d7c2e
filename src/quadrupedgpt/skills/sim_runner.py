"""Skills on the simulated Go2: :class:`SimSkillRunner` implements :class:`~.runner.SkillRunner`.

Every motion is physics: the runner steps MuJoCo with a :class:`~.motion.PostureController` that follows
minimum-jerk joint trajectories between :mod:`~.poses` postures; nothing is ever written into the
joint positions. While a motion runs the runner logs the body (:class:`MotionLog`) and stops early on a
fall (tilt beyond ``fall_tilt_rad``, or the base touching the ground when it did not at
the start; touching furniture or a wall, marked with :meth:`SimGo2.set_obstacles`, is a collision, not a
fall). Between skills the controller
holds the last posture. Other controllers (the navigation layer's walking) drive the same ``sim``
through :meth:`SimSkillRunner.drive`, after which the runner holds the joints where they ended.

The runner checks the simulation's health on every step (:func:`~quadrupedgpt.robot.health.unstable_reason`:
MuJoCo warnings, non-finite state or torques). Once it is unstable the motion stops, ``unstable`` keeps
the reason, the skill that was running fails with ``data["unstable"]`` (``ending`` ``unstable``), and
every later skill fails the same way at once: an unstable simulation is never read as a fall to recover
from, nor as a success.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from quadrupedgpt.errors import RobotError, SkillError
from quadrupedgpt.estimation.senses import RobotSenses
from quadrupedgpt.robot.base import RobotState
from quadrupedgpt.robot.command import MotorCommand
from quadrupedgpt.robot.go2 import FOOT_RADIUS_M
from quadrupedgpt.robot.health import unstable_reason
from quadrupedgpt.robot.placement import place_standing
from quadrupedgpt.robot.sim import SimGo2, build_model
from quadrupedgpt.skills.measure import BodyMeasure, PostureThresholds, classify_posture
from quadrupedgpt.skills.motion import JointTrajectory, PostureController, PostureGains
from quadrupedgpt.skills.poses import BodyPose, pose_joints
from quadrupedgpt.skills.registry import Posture, SkillCall
from quadrupedgpt.skills.runner import Outcome, SkillResult, prepare
from quadrupedgpt.skills.speech import SilentSpeaker, Speaker

SimSkill = Callable[["SimSkillRunner", SkillCall], Outcome]


@dataclass(frozen=True)
class SimSkillConfig:
    """Timing and limits of simulated skills (s, rad)."""

    gains: PostureGains = field(default_factory=PostureGains)
    settle_s: float = 0.4
    callback_hz: float = 50.0
    max_speech_hold_s: float = 2.0
    fall_tilt_rad: float = 1.0
    thresholds: PostureThresholds = field(default_factory=PostureThresholds)


@dataclass
class MotionLog:
    """Per-physics-step samples of a motion: time, height, roll, pitch, foot heights, joint speed,
    the controller's peak torque demand as a fraction of the limit; ``fell`` with its reason."""

    time_s: list[float] = field(default_factory=list)
    height_m: list[float] = field(default_factory=list)
    roll_rad: list[float] = field(default_factory=list)
    pitch_rad: list[float] = field(default_factory=list)
    foot_heights_m: list[np.ndarray] = field(default_factory=list)
    max_joint_speed_rps: float = 0.0
    peak_torque_ratio: float = 0.0
    fell: str | None = None
    unstable: str | None = None

    def add(self, m: BodyMeasure, dq: np.ndarray) -> None:
        self.time_s.append(m.time_s)
        self.height_m.append(m.height_m)
        self.roll_rad.append(m.roll_rad)
        self.pitch_rad.append(m.pitch_rad)
        self.foot_heights_m.append(m.foot_heights_m)
        self.max_joint_speed_rps = max(self.max_joint_speed_rps, float(np.abs(dq).max()))

    def between(self, t0: float, t1: float) -> np.ndarray:
        """Boolean mask of the samples with t0 <= time < t1."""
        t = np.asarray(self.time_s)
        return (t >= t0) & (t < t1)

    def summary(self) -> dict[str, Any]:
        return {"max_joint_speed_rps": round(self.max_joint_speed_rps, 3),
                "peak_torque_ratio": round(self.peak_torque_ratio, 3), "fell": self.fell,
                **({"unstable": self.unstable} if self.unstable else {})}


def standing_sim(terrain: Any = None) -> SimGo2:
    """A Go2 on flat ground (or ``terrain``'s start) in the skills' standing pose, feet on the ground."""
    sim = SimGo2(build_model(terrain))
    x, y = sim.start_pos[:2]
    place_standing(sim, float(x), float(y))
    return sim


class SimSkillRunner:
    """Runs the built-in skills (and registered ones) on a :class:`SimGo2`.

    ``speaker``: where ``speaking`` goes (default: a silent record). ``ground_z``: the ground height
    under the robot; by default it is re-estimated before each skill as the mean height of the feet in
    contact (so skills measure correctly after walking onto a raised patch). ``on_step(sim)`` is
    called at ``callback_hz`` while skills run (for video frames or a viewer). ``skills``: name -> implementation; defaults to
    :data:`quadrupedgpt.skills.sim_skills.SIM_SKILLS`.
    """

    def __init__(self, sim: SimGo2, config: SimSkillConfig = SimSkillConfig(), speaker: Speaker | None = None,
                 ground_z: float | None = None, on_step: Callable[[SimGo2], None] | None = None,
                 skills: dict[str, SimSkill] | None = None, senses: RobotSenses | None = None):
        from quadrupedgpt.skills.sim_skills import SIM_SKILLS  # the skills import this module

        self.sim, self.config = sim, config
        # what the controllers read (the estimated state; the elevation map for walking); started here,
        # at the pose the robot was placed at, and updated at every step of every motion and walk
        self.senses = senses
        if senses is not None:
            senses.start()
        self.speaker = speaker if speaker is not None else SilentSpeaker()
        self._fixed_ground = ground_z is not None
        self.ground_z = float(sim.start_pos[2]) if ground_z is None else float(ground_z)
        self.on_step = on_step
        self.skills: dict[str, SimSkill] = dict(SIM_SKILLS if skills is None else skills)
        self.controller = PostureController(sim.torque_limits, config.gains)
        self.controller.reset(self.sensed())
        self._callback_every = max(1, round(1.0 / (config.callback_hz * sim.control_dt_s)))
        self._steps = 0
        self.unstable: str | None = None     # why the simulation became untrustworthy (sticky)

    def sensed(self) -> RobotState:
        """The state the robot's controllers read: the estimate of its senses (the simulator's own
        state only without senses)."""
        return self.senses.state if self.senses is not None else self.sim.state()

    # -- the SkillRunner protocol ----------------------------------------------------------------
    def measure(self) -> BodyMeasure:
        return BodyMeasure.of(self.sim.state(), self.ground_z)

    def posture(self) -> Posture | None:
        return classify_posture(self.measure(), self.config.thresholds)

    def update_ground(self) -> float:
        """Re-estimate ``ground_z`` from the feet in contact (kept when none is, or when it was given)."""
        state = self.sim.state()
        contact = state.foot_contact
        if not self._fixed_ground and contact.any():
            self.ground_z = float(np.mean(state.foot_pos[contact, 2]) - FOOT_RADIUS_M)
        return self.ground_z

    def run(self, skill_name: str, args: dict[str, Any] | None = None) -> SkillResult:
        start = self.sim.time_s
        if self.unstable is not None:
            return SkillResult(False, f"unstable: the simulation is no longer trustworthy ({self.unstable})",
                               start, start, {"unstable": self.unstable, "ending": "unstable"}, skill_name,
                               dict(args or {}))
        self.update_ground()
        call = prepare(skill_name, args, self.posture(), set(self.skills))
        try:
            outcome = self.skills[call.name](self, call)
        except Exception:
            if self.unstable is None:
                raise
            outcome = Outcome(False, "")   # the skill tripped over the blown-up state: reported below
        if self.unstable is not None:
            return SkillResult(False, f"unstable: {self.unstable}", start, self.sim.time_s,
                               {**outcome.data, "unstable": self.unstable, "ending": "unstable"}, call.name,
                               dict(call.args))
        data = {**outcome.data, "final": self.measure().as_dict()}
        posture = self.posture()
        data["posture"] = posture.value if posture is not None else None
        return SkillResult(outcome.ok, outcome.reason, start, self.sim.time_s, data, call.name, dict(call.args))

    def register(self, name: str, skill: SimSkill) -> None:
        """Add or replace a skill implementation (e.g. ``navigate_to`` from the navigation layer)."""
        self.skills[name] = skill

    # -- motions ---------------------------------------------------------------------------------
    def joints(self, pose: BodyPose | np.ndarray) -> np.ndarray:
        if isinstance(pose, BodyPose):
            return pose_joints(pose, self.sim.joint_ranges)
        return np.asarray(pose, dtype=float)

    def move_through(self, poses: list[BodyPose | np.ndarray], durations_s: list[float],
                     settle_s: float | None = None, falls: bool = True) -> MotionLog:
        """Follow a minimum-jerk trajectory from the measured joints through ``poses``, then hold the
        last one for ``settle_s``; returns the log (stops early on a fall). ``falls=False`` is for
        motions meant to start and pass through large tilts (righting after a fall): no fall check."""
        if len(poses) != len(durations_s):
            raise SkillError(f"{len(poses)} poses need {len(poses)} durations, got {len(durations_s)}")
        state = self.sensed()
        traj = JointTrajectory.through(state.q, [self.joints(p) for p in poses], list(durations_s))
        self.controller.follow(traj, state.time_s)
        settle = self.config.settle_s if settle_s is None else settle_s
        return self._advance(traj.duration_s + settle, falls=falls)

    def hold(self, duration_s: float, falls: bool = True) -> MotionLog:
        """Keep the current joint targets for ``duration_s`` of simulated time (``falls=False``: no fall
        check, the time passes whatever the body does)."""
        return self._advance(duration_s, falls=falls)

    def drive(self, compute: Callable[[RobotState], MotorCommand], duration_s: float,
              falls: bool = True) -> MotionLog:
        """Run another controller's ``compute(state) -> MotorCommand`` for ``duration_s`` (``state``:
        :meth:`sensed`), then hold the joints where it left them (``falls`` as in :meth:`hold`)."""
        log = self._advance(duration_s, compute, falls=falls)
        self.controller.reset(self.sensed())
        return log

    def _advance(self, duration_s: float, compute: Callable[[RobotState], MotorCommand] | None = None,
                 falls: bool = True) -> MotionLog:
        sim, cfg, log = self.sim, self.config, MotionLog()
        self.controller.peak_demand = np.zeros(12)
        fn = compute if compute is not None else self.controller.compute
        lying = sim.body_contact()   # a motion may start lying down (stand_up after a collapse)
        for _ in range(round(duration_s / sim.control_dt_s)):
            if self.unstable is not None:
                log.unstable = self.unstable
                break
            why = unstable_reason(sim.data)
            if why is not None:
                self.unstable = log.unstable = f"{why} at t={sim.time_s:.2f} s"
                break
            state = sim.state()
            m = BodyMeasure.of(state, self.ground_z)
            log.add(m, state.dq)
            touching = sim.body_contact() if falls else False
            if falls and (m.tilt_rad > cfg.fall_tilt_rad or (touching and not lying)):
                log.fell = f"fell at t={m.time_s:.2f} s (tilt {m.tilt_rad:.2f} rad, body on the ground {touching})"
                break
            if compute is not None and (why := unstable_reason(sim.data, state)) is not None:
                self.unstable = log.unstable = f"{why} at t={sim.time_s:.2f} s"   # another controller may
                break                                                             # never return on NaN
            try:
                out = fn(self.sensed())
            except RobotError as exc:         # a motor command or a sensor reading that is not finite
                self.unstable = log.unstable = f"{exc} at t={sim.time_s:.2f} s"
                break
            sim.apply_command(out)
            sim.step()
            if self.senses is not None:
                self.senses.observe(out)
            self._steps += 1
            if self.on_step is not None and self._steps % self._callback_every == 0:
                self.on_step(sim)
        if compute is None:
            log.peak_torque_ratio = float((self.controller.peak_demand / sim.torque_limits).max())
        return log
