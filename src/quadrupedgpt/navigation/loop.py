"""The closed navigation loop on the simulated Go2.

Every 1/``camera_hz`` s: the head camera renders an RGB-D frame, the segmenter labels it, the mapper
fuses it and the navigator replans (raised terrain grown by ``edge_margin_m``, :mod:`.edges`) (global policy: goal in memory, else the nearest frontier; local
policy: fast marching on the cost map). At ``command_hz`` the waypoint becomes a rate-limited velocity
command, the terrain category just ahead of the robot on the map picks the behaviour parameters
(blended, see :mod:`.gaits`) and the :class:`Monitor` samples; the MPC controller runs at the physics
rate through :meth:`SimSkillRunner.drive`, which also stops on a fall.

Endings (:class:`Ending`): ``reached`` (the navigator is within ``success_radius_m`` of the goal
instance), ``timeout``, ``fell`` (a fall after ``max_recoveries`` stand_up attempts), ``no_reachable_goal``
(the goal is not in memory, or walled in by cost-1 cells, and no reachable frontier is left),
``camera_lost`` (the camera or the segmenter stopped delivering: a PerceptionError or RenderError) and
``unstable`` (the simulation stopped being trustworthy, see :mod:`quadrupedgpt.robot.health`).
A terrain must be seen ahead for ``switch_dwell_s`` before the gait switches (no flapping at edges).
"""

from __future__ import annotations

import dataclasses
import enum
import math
import time
from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.errors import PerceptionError
from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.locomotion.mpc_controller import MPCController
from quadrupedgpt.mapping.detections import Detection
from quadrupedgpt.mapping.geometry import Pose2D
from quadrupedgpt.mapping.mapper import Mapper
from quadrupedgpt.navigation.config import NavConfig
from quadrupedgpt.navigation.edges import EdgeMarginMap
from quadrupedgpt.navigation.gaits import GaitBlender, GaitSource, benchmark_terrain, rise_ahead
from quadrupedgpt.navigation.heightmap import HeightMap
from quadrupedgpt.navigation.monitor import Monitor, fall_reason
from quadrupedgpt.navigation.task import NavTask
from quadrupedgpt.perception.camera import Camera, camera_mount
from quadrupedgpt.planning.follow import velocity_command
from quadrupedgpt.planning.navigator import NavGoal, Navigator, NavStatus, NavStep
from quadrupedgpt.render import RenderError
from quadrupedgpt.robot.base import RobotState
from quadrupedgpt.skills.sim_runner import SimSkillRunner

_TERRAIN_PRIORITY = ("stairs", "slope", "bed", "mattress", "gravel", "grass")


class Ending(str, enum.Enum):
    REACHED = "reached"
    TIMEOUT = "timeout"
    FELL = "fell"
    NO_REACHABLE_GOAL = "no_reachable_goal"
    CAMERA_LOST = "camera_lost"
    UNSTABLE = "unstable"


@dataclass
class NavOutcome:
    """How a navigate_to run ended, and what it measured (``monitor.track``)."""

    ending: Ending
    reason: str
    sim_time_s: float
    wall_s: float
    frames: int
    recoveries: int
    gait_switches: list[tuple[float, str]] = field(default_factory=list)
    last_step: NavStep | None = None

    @property
    def ok(self) -> bool:
        return self.ending is Ending.REACHED


class NavigationLoop:
    """One navigate_to run on ``runner.sim``; call :meth:`run` once."""

    def __init__(self, runner: SimSkillRunner, camera: Camera, segmenter, heights: HeightMap, task: NavTask,
                 gaits: GaitSource, monitor: Monitor, config: NavConfig = NavConfig(),
                 map_size_cells: int = 400) -> None:
        self.runner, self.sim, self.camera, self.segmenter = runner, runner.sim, camera, segmenter
        self.heights, self.task, self.gaits, self.monitor, self.cfg = heights, task, gaits, monitor, config
        self.senses = runner.senses
        # the ground the controller walks on and the gaits are chosen by: the runner's senses (the
        # elevation map by default); a runner without senses walks on the world's own heights
        self.ground = self.senses.ground_height if self.senses is not None else heights
        self._mount = camera_mount(self.sim, camera.camera_id)
        state = runner.sensed()
        self.mapper = Mapper.at_start(self._pose(state), size_cells=map_size_cells)
        planning_map = EdgeMarginMap(self.mapper.map, config.edge_margin_m)
        self.nav = Navigator(planning_map, self.mapper.memory, config.navigator)
        self.nav.set_goal(task.goal)
        self.explorer = Navigator(planning_map, self.mapper.memory, config.navigator)
        self.explorer.set_goal(NavGoal("__nothing_to_find__"))
        self.ctrl = MPCController(ground_height=self.ground, joint_damping=self.sim.joint_damping,
                                  speed_limit=self.senses.speed_limit if self.senses is not None else None)
        self.terrain, self._candidate, self._seen_for = "flat", "flat", 0.0
        self.blender = GaitBlender(gaits.params_for("flat"), config.blend_s)
        self.switches: list[tuple[float, str]] = [(round(state.time_s, 2), "flat")]
        self.ctrl.reset(state, self.blender.current)
        self.cmd = np.zeros(3)
        self.waypoint: np.ndarray | None = None
        self.names = [c for c in task.categories if c != "floor"]
        attrs = " ".join(task.goal.attributes.values())
        self._goal_query = f"{attrs} {task.goal.category}" if attrs else ""
        self._k = 0
        self._substeps = max(1, round(1.0 / (config.command_hz * self.sim.control_dt_s)))

    @staticmethod
    def _pose(state: RobotState) -> Pose2D:
        return Pose2D(float(state.base_pos[0]), float(state.base_pos[1]), float(state.rpy[2]))

    def _feet_down(self, max_s: float) -> None:
        """Walk in place, one physics step at a time, until all four feet touch (at most ``max_s``,
        stopping at a fall)."""
        sim = self.sim
        for _ in range(round(max_s / sim.control_dt_s)):
            if self.runner.sensed().foot_contact.all() or self.runner.drive(self._compute, sim.control_dt_s).fell:
                return

    # -- per physics step ------------------------------------------------------------------------
    def _compute(self, state: RobotState) -> np.ndarray:
        if self._k % self._substeps == 0:
            self._command_tick(state)
        self._k += 1
        if self.senses is not None:
            self.ctrl.latency_s = self.senses.latency_s
        vx, vy, wz = self.cmd
        return self.ctrl.compute(state, VelocityCommand(vx=vx, vy=vy, wz=wz), self.blender.current)

    def _command_tick(self, state: RobotState) -> None:
        dt, cfg = self._substeps * self.sim.control_dt_s, self.cfg
        pose = self._pose(state)
        want = np.array(velocity_command(pose, self.waypoint, cfg.follow))
        lim = np.array([cfg.accel_mps2, cfg.accel_mps2, cfg.yaw_accel_rps2]) * dt
        self.cmd = self.cmd + np.clip(want - self.cmd, -lim, lim)
        category = self._category_ahead(pose)
        rise = rise_ahead(self.ground, pose.x, pose.y, pose.yaw) if self.ground is not None else 0.0
        terrain = benchmark_terrain(category, rise)
        self._seen_for = self._seen_for + dt if terrain == self._candidate else 0.0
        self._candidate = terrain
        if terrain != self.terrain and self._seen_for >= cfg.switch_dwell_s:
            self.terrain = terrain
            self.blender.set_target(self.gaits.params_for(terrain))
            self.switches.append((round(state.time_s, 2), terrain))
        self.blender.advance(dt)
        self.monitor.sample(state, dt)

    def _category_ahead(self, pose: Pose2D) -> str:
        m = self.mapper.map
        a = self.cfg.terrain_lookahead_m
        cells = [m.geometry.world_to_cell(np.array([pose.x + d * math.cos(pose.yaw),
                                                    pose.y + d * math.sin(pose.yaw)])) for d in (0.0, a)]
        for name in _TERRAIN_PRIORITY:
            if m.has_category(name):
                ch = m.channel(name)
                if any(ch[int(r), int(c)] > 0 for r, c in cells if 0 <= r < ch.shape[0] and 0 <= c < ch.shape[1]):
                    return name
        return "floor"

    # -- per camera frame ------------------------------------------------------------------------
    def _detections(self, frame) -> list[Detection]:
        """One detection per instance with its attributes where the segmenter can (the oracle); else a
        mask per category plus one for the goal phrase with the goal's attributes (e.g. its colour)."""
        if hasattr(self.segmenter, "segment_instances"):
            return [Detection(name, mask, frame.labels[uid][2])
                    for name, per_uid in self.segmenter.segment_instances(frame, self.names).items()
                    for uid, mask in per_uid.items()]
        masks = self.segmenter.segment(frame, self.names)
        dets = [Detection(n, m) for n, m in masks.items() if n != self.task.goal.category or not self._goal_query]
        if self._goal_query:
            goal = self.segmenter.segment(frame, [self._goal_query])[self._goal_query]
            dets.append(Detection(self.task.goal.category, goal, dict(self.task.goal.attributes)))
        return dets

    def _perceive_and_plan(self, frame_index: int) -> NavStep | None:
        state = self.runner.sensed()
        pose = self._pose(state)
        frame = self.camera.render(self.sim.data)
        # the frame sits where the robot thinks its camera is: the estimated base pose times the mount
        base = np.eye(4)
        base[:3, :3], base[:3, 3] = state.base_rot, state.base_pos
        frame = dataclasses.replace(frame, cam_to_world=base @ self._mount)
        self.mapper.update(frame, self._detections(frame), robot_pose=pose)
        if frame_index % self.cfg.plan_every:
            return None
        step = self.nav.step(pose, self.task.plan_costs)
        if step.status is NavStatus.UNREACHABLE:
            explore = self.explorer.step(pose, self.task.plan_costs)
            if explore.status is NavStatus.EXPLORING:
                return explore
            return NavStep(NavStatus.UNREACHABLE, None, step.goal_xy, None, step.cost_map, step.instance_id,
                           step.message + "; nothing reachable left to explore")
        return step

    def run(self) -> NavOutcome:
        t0_wall, cfg, sim = time.perf_counter(), self.cfg, self.sim
        t_end = sim.time_s + cfg.timeout_s
        frames, recoveries, last = 0, 0, None
        ending, reason = Ending.TIMEOUT, f"goal not reached within {cfg.timeout_s:.0f} s"
        while sim.time_s < t_end:
            try:
                step = self._perceive_and_plan(frames)
            except (PerceptionError, RenderError) as exc:
                ending, reason = Ending.CAMERA_LOST, f"no camera frame at t={sim.time_s:.2f} s: {exc}"
                break
            frames += 1
            if step is not None:
                last = step
                if step.status is NavStatus.REACHED:
                    ending, reason = Ending.REACHED, step.message
                    break
                if step.status in (NavStatus.UNREACHABLE, NavStatus.EXHAUSTED):
                    ending, reason = Ending.NO_REACHABLE_GOAL, step.message
                    break
                self.waypoint = step.waypoint_xy
            log = self.runner.drive(self._compute, 1.0 / cfg.camera_hz)
            if log.unstable:
                ending, reason = Ending.UNSTABLE, log.unstable
                break
            fell = log.fell or fall_reason(sim.state(), self.heights)
            if fell:
                self.monitor.track.falls += 1
                if recoveries >= cfg.max_recoveries:
                    ending, reason = Ending.FELL, f"fell ({fell}) after {recoveries} recovery attempt(s)"
                    break
                recoveries += 1
                result = self.runner.run("stand_up")
                if not result.ok:
                    ending, reason = Ending.FELL, f"fell ({fell}); stand_up failed: {result.reason}"
                    break
                self.cmd[:] = 0.0
                self.ctrl.reset(self.runner.sensed(), self.blender.current)
        self.waypoint = None
        self.cmd[:] = 0.0
        if ending not in (Ending.FELL, Ending.UNSTABLE) and cfg.settle_s > 0:
            self.runner.drive(self._compute, cfg.settle_s)
            self._feet_down(cfg.feet_down_s)
        return NavOutcome(ending, reason, sim.time_s, time.perf_counter() - t0_wall, frames, recoveries,
                          self.switches, last)
