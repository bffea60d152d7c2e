"""The closed navigation loop on the simulated Go2.

Every 1/``camera_hz`` s: the head camera renders an RGB-D frame, the segmenter labels it, the mapper
fuses it and the navigator replans (raised terrain grown by ``edge_margin_m``, :mod:`.edges`) (global policy: goal in memory, else the nearest frontier; local
policy: fast marching on the cost map). At ``command_hz`` the waypoint becomes a rate-limited velocity
command, the terrain category just ahead of the robot on the map picks the behaviour parameters
(blended, see :mod:`.gaits`) and the :class:`Monitor` samples; the MPC controller runs at the physics
rate through :meth:`SimSkillRunner.drive`, which also stops on a fall.

Endings: :class:`~.endings.Ending`. The map may be the run's (``mapper``: the walks before this one
built it) and ``on_event(kind, **fields)`` hears every change of the navigator's status, every gait
switch and every stand_up inside the walk (the agent writes them to its trace).
A walk that finds nothing left to explore first turns in place once to look around (the head camera
sees 58 degrees) and gives up only after a full turn.
A task that goes ``through`` categories walks via a point inside each (:mod:`.through`) and ends
``through_not_done`` when one cannot be walked.
A terrain must be seen ahead for ``switch_dwell_s`` before the gait switches (no flapping at edges).
Before giving up (``not_found``, ``no_reachable_goal``) the robot turns once in place where it stands
(``scan_wz_rps``; at most once within ``scan_spacing_m``): the head camera sees less than a quarter turn.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.errors import PerceptionError
from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.locomotion.mpc_controller import MPCController
from quadrupedgpt.mapping.detections import Detection
from quadrupedgpt.mapping.geometry import Pose2D
from quadrupedgpt.mapping.mapper import Mapper
from quadrupedgpt.navigation.config import NavConfig
from quadrupedgpt.navigation.edges import EdgeMarginMap, outside_area
from quadrupedgpt.navigation.endings import Ending
from quadrupedgpt.navigation.gaits import (
    MAX_STEP_M,
    SPEED_CAP,
    STEP_BEHIND_M,
    STEP_LOOKAHEAD_M,
    GaitBlender,
    GaitSource,
    benchmark_terrain,
    rise_ahead,
)
from quadrupedgpt.navigation.heightmap import WALKABLE, HeightMap
from quadrupedgpt.navigation.monitor import Monitor, fall_reason
from quadrupedgpt.navigation.task import NavTask
from quadrupedgpt.navigation.through import ThroughPlanner, map_shares
from quadrupedgpt.perception.camera import Camera, camera_mount
from quadrupedgpt.planning.follow import velocity_command
from quadrupedgpt.planning.navigator import NavGoal, Navigator, NavStatus, NavStep, seen_instead
from quadrupedgpt.render import RenderError
from quadrupedgpt.robot.base import RobotState
from quadrupedgpt.skills.sim_runner import SimSkillRunner

_TERRAIN_PRIORITY = ("stairs", "slope", "bed", "mattress", "gravel", "grass")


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
                 map_size_cells: int = 400, mapper: Mapper | None = None,
                 on_event: Callable[..., None] | None = None,
                 area: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        self.runner, self.sim, self.camera, self.segmenter = runner, runner.sim, camera, segmenter
        self.heights, self.task, self.gaits, self.monitor, self.cfg = heights, task, gaits, monitor, config
        self.senses = runner.senses
        # the ground the controller walks on and the gaits are chosen by: the runner's senses (the
        # elevation map by default); a runner without senses walks on the world's own heights
        self.ground = self.senses.ground_height if self.senses is not None else heights
        self._mount = camera_mount(self.sim, camera.camera_id)
        state = runner.sensed()
        # the run's one map (a walk before this one left it), else a new one centred where the robot stands
        self.mapper = mapper if mapper is not None else Mapper.at_start(self._pose(state), size_cells=map_size_cells)
        self._emit = on_event if on_event is not None else (lambda kind, **fields: None)
        # the area the walk may use (world rectangle lo, hi): nothing outside is explored or walked to
        outside = None if area is None else outside_area(self.mapper.map.geometry, *area)
        planning_map = EdgeMarginMap(self.mapper.map, config.edge_margin_m, outside=outside)
        self.nav = Navigator(planning_map, self.mapper.memory, config.navigator)
        self.nav.set_goal(task.goal, start_xy=state.base_pos[:2])
        self.explorer = Navigator(planning_map, self.mapper.memory, config.navigator)
        self.explorer.set_goal(NavGoal("__nothing_to_find__"))
        self.through = ThroughPlanner(task.through, planning_map, self.mapper.memory, config.navigator)
        self.ctrl = MPCController(ground_height=self.ground, joint_damping=self.sim.joint_damping,
                                  speed_limit=self.senses.speed_limit if self.senses is not None else None)
        self.terrain, self._candidate, self._seen_for = "flat", "flat", 0.0
        self.blender = GaitBlender(gaits.params_for("flat"), config.blend_s)
        self.switches: list[tuple[float, str]] = [(round(state.time_s, 2), "flat")]
        self.ctrl.reset(state, self.blender.current)
        self._floor_z = self._ground_at(state.base_pos[0], state.base_pos[1])   # what "raised" is above
        self.cmd = np.zeros(3)
        self.waypoint: np.ndarray | None = None
        self.walked: list[tuple[float, float]] = []     # the estimated base positions at the command rate
        self.names = [c for c in task.categories if c != "floor"]
        attrs = " ".join(task.goal.attributes.values())
        self._goal_query = f"{attrs} {task.goal.category}" if attrs else ""
        self._k = 0
        # a look-around turn: until when (sim s), where it started, where whole turns were made
        self._scan_until, self._scan_from, self._scans = -1.0, None, []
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
        if state.time_s < self._scan_until:
            want = np.array([0.0, 0.0, cfg.scan_wz_rps])
        if self.terrain in SPEED_CAP:
            vmax, wmax = SPEED_CAP[self.terrain]
            want = np.clip(want, [-vmax, -vmax, -wmax], [vmax, vmax, wmax])
        lim = np.array([cfg.accel_mps2, cfg.accel_mps2, cfg.yaw_accel_rps2]) * dt
        self.cmd = self.cmd + np.clip(want - self.cmd, -lim, lim)
        category = self._category_ahead(pose)
        rise = step = 0.0
        if self.ground is not None:
            rise = rise_ahead(self.ground, pose.x, pose.y, pose.yaw)
            far = rise_ahead(self.ground, pose.x, pose.y, pose.yaw, STEP_LOOKAHEAD_M)
            # the step just left behind counts until the hind legs are down too (a gait and speed
            # change while they step off the bed tipped the Go2 over)
            back = rise_ahead(self.ground, pose.x, pose.y, pose.yaw + math.pi, STEP_BEHIND_M)
            # a rise measured on furniture or a wall (a chair's seat, a table's edge) is no step
            steps = [s for s, d, turn in ((rise, 0.6, 0.0), (far, STEP_LOOKAHEAD_M, 0.0), (back, STEP_BEHIND_M, math.pi))
                     if abs(s) <= MAX_STEP_M and self._walkable_at(pose.x + d * math.cos(pose.yaw + turn),
                                                                   pose.y + d * math.sin(pose.yaw + turn))]
            step = max(steps, key=abs, default=0.0)
        terrain = benchmark_terrain(category, rise, self._ground_at(pose.x, pose.y) - self._floor_z, step)
        self._seen_for = self._seen_for + dt if terrain == self._candidate else 0.0
        self._candidate = terrain
        if terrain != self.terrain and self._seen_for >= cfg.switch_dwell_s:
            self.terrain = terrain
            self.blender.set_target(self.gaits.params_for(terrain))
            self.switches.append((round(state.time_s, 2), terrain))
            self._emit("nav_gait", t=round(state.time_s, 2), terrain=terrain)
        self.blender.advance(dt)
        self.walked.append((pose.x, pose.y))          # the robot's own track (estimated)
        self.monitor.sample(self.sim.state(), dt)     # the judge's track: the simulator's truth

    def _walkable_at(self, x: float, y: float, reach_cells: int = 2) -> bool:
        """Whether the robot's map labels nothing it cannot walk on (furniture, walls, objects) within
        ``reach_cells`` of ``(x, y)``."""
        m = self.mapper.map
        r, c = (int(v) for v in m.geometry.world_to_cell(np.array([x, y], float)))
        for name in m.categories:
            if name in WALKABLE:
                continue
            if m.channel(name)[max(r - reach_cells, 0):r + reach_cells + 1, max(c - reach_cells, 0):c + reach_cells + 1].any():
                return False
        return True

    def _ground_at(self, x: float, y: float) -> float:
        if self.ground is None:
            return 0.0
        z = float(np.asarray(self.ground(np.array([x]), np.array([y])), float).reshape(-1)[0])
        return z if math.isfinite(z) else 0.0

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
        via = self.through.step(pose, self.task.plan_costs, state.time_s)
        if via is not None or self.through.failed:
            return via
        step = self.nav.step(pose, self.task.plan_costs)
        if step.status is NavStatus.UNREACHABLE:
            explore = self.explorer.step(pose, self.task.plan_costs)
            if explore.status is NavStatus.EXPLORING:
                return explore
            return NavStep(NavStatus.UNREACHABLE, None, step.goal_xy, None, step.cost_map, step.instance_id,
                           step.message + "; nothing reachable left to explore")
        return step

    def _look_around(self) -> bool:
        """Go on with (True) or start a turn in place; False when a whole one was made within
        ``scan_spacing_m``: the navigators then drop the frontier they reached that is still frontier."""
        t, xy = self.sim.time_s, self.runner.sensed().base_pos[:2].copy()
        if t < self._scan_until:
            return True
        if self._scan_from is not None:                  # a whole turn ended
            self._scans.append(self._scan_from)
            self._scan_from = None
        if any(np.hypot(*(xy - p)) < self.cfg.scan_spacing_m for p in self._scans):
            self.nav.looked_around(xy)
            self.explorer.looked_around(xy)
            return False
        self._scan_from = xy
        self._scan_until = t + 1.1 * 2 * math.pi / self.cfg.scan_wz_rps
        return True

    def _given_up(self, step: NavStep) -> tuple[Ending, str]:
        if step.status is NavStatus.EXHAUSTED:
            return Ending.NOT_FOUND, f"{step.message}; {seen_instead(self.mapper.memory, self.task.goal)}"
        return Ending.NO_REACHABLE_GOAL, step.message

    def through_shares(self) -> dict[str, float]:
        """The share of the walked path on each ``through`` category, by the robot's own map."""
        track = np.asarray(self.walked, float).reshape(-1, 2)
        return map_shares(self.mapper.map, self.task.through, track)

    def run(self) -> NavOutcome:
        t0_wall, cfg, sim = time.perf_counter(), self.cfg, self.sim
        t_end = sim.time_s + cfg.timeout_s
        frames, recoveries, last, status = 0, 0, None, None
        ending, reason = Ending.TIMEOUT, f"goal not reached within {cfg.timeout_s:.0f} s"
        while sim.time_s < t_end:
            try:
                step = self._perceive_and_plan(frames)
            except (PerceptionError, RenderError) as exc:
                ending, reason = Ending.CAMERA_LOST, f"no camera frame at t={sim.time_s:.2f} s: {exc}"
                break
            frames += 1
            if self.through.failed:
                ending, reason = Ending.THROUGH_NOT_DONE, self.through.failed
                break
            if step is not None:
                last = step
                if step.status is not status:     # the trace gets every change: exploring, to the goal, ...
                    status = step.status
                    self._emit("nav_status", t=round(sim.time_s, 2), status=status.value, message=step.message,
                               goal_xy=None if step.goal_xy is None else [round(float(v), 2) for v in step.goal_xy])
                if step.status is NavStatus.REACHED:
                    why = self.through.check_at_goal(self.through_shares())
                    ending, reason = (Ending.THROUGH_NOT_DONE, why) if why else (Ending.REACHED, step.message)
                    break
                if step.status in (NavStatus.UNREACHABLE, NavStatus.EXHAUSTED):
                    if not self._look_around():
                        ending, reason = self._given_up(step)
                        break
                elif step.waypoint_xy is None:               # only frontier just reached is left
                    self._look_around()
                else:                                        # new frontier: a turn stops there
                    self._scan_until, self._scan_from = -1.0, None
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
                self._emit("nav_recovery", t=round(sim.time_s, 2), why=fell, skill="stand_up", ok=result.ok,
                           reason=result.reason)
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
