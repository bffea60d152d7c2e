"""The default, model-based locomotion controller: gait clock + convex MPC stance forces + swing PD.

Per physics step (200 Hz):
  * the gait clock (frequency f, gait offsets θ) says which feet stand and which swing;
  * every ``mpc_period_steps`` the convex MPC (:mod:`.mpc`) plans ground reaction forces that track the
    commanded base velocity, the body height h_z above the estimated ground plane and the body pitch φ
    (relative to that plane; positive is nose down); with an elevation map each foot's force keeps to
    the friction pyramid about the map's normal under that foot (:func:`.terrain_estimate.map_normals`), so that a foot
    on a steep face of rough ground is not pushed down it;
  * stance legs apply τ = −Jᵀ f; swing legs follow the swing trajectory (apex h_f) towards a Raibert
    foothold placed at the stance width s_y: the motor drivers track its inverse kinematics with joint
    PD on top of the gravity/Coriolis feed-forward (the output is a :class:`MotorCommand`, so a late
    command delays set-points, not the feedback).

With an elevation map and an edge ahead (a rise steeper than ``edge_slope``), three step-down aids
switch on for a while: swing feet clear the map's edges (:func:`.swing.clearance_profile`), footholds
move off edges and far enough past a drop that the calf clears it (:func:`.terrain_estimate.
shin_clear_footholds`), and a foot due to touch down that is still above the map holds the gait clock
and keeps reaching down, while feet that have landed stand. Smooth slopes and rough ground keep the
plain controller.

Body heights outside what the Go2's legs can hold while walking are clipped to
[MIN_BODY_HEIGHT_M, MAX_BODY_HEIGHT_M] with a warning.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.locomotion.gait import GaitClock, desired_contact
from quadrupedgpt.locomotion.mpc import ConvexMPC, MPCConfig, SRBModel
from quadrupedgpt.locomotion.swing import clearance_profile, raibert_foothold, swing_reference_clear
from quadrupedgpt.locomotion.terrain_estimate import (GroundPlane, MapGround, adapt_footholds, map_normals,
                                                      shin_clear_footholds)
from quadrupedgpt.robot import go2
from quadrupedgpt.robot.base import RobotState
from quadrupedgpt.robot.command import MotorCommand

log = logging.getLogger(__name__)
_WARNED_HEIGHTS: set[float] = set()


@dataclass(frozen=True)
class MPCControllerConfig:
    physics_dt_s: float = 0.005
    mpc_period_steps: int = 4
    mpc: MPCConfig = field(default_factory=MPCConfig)
    stance_kd: float = 0.0
    swing_joint_kp: float = 120.0
    swing_joint_kd: float = 3.0
    foothold_gain: float = 0.08
    terrain_pitch_gain: float = 1.0
    terrain_roll_gain: float = 0.0
    adapt_footholds: bool = False     # with an elevation map: step on the flattest spot nearby (opt-in)
    # with an elevation map: each foot's friction pyramid follows the map's slope under it (over
    # +-local_normal_m, see map_normals), not the body's ground plane; None: the plane for every foot.
    # Where the map under a foot is flatter than the plane by more than tread_margin (in rise over run:
    # a stair tread, the top of a drop) the plane's pyramid stays, which walked stairs better.
    local_normal_m: float | None = 0.03
    tread_margin: float = 0.1
    # step-down aids (with an elevation map, on for edge_memory_s after a rise steeper than edge_slope
    # within edge_lookahead_m ahead of a foot)
    edge_slope: float = 1.5
    edge_lookahead_m: float = 0.3
    edge_memory_s: float = 0.6
    swing_clearance_m: float | None = 0.03   # swing feet clear the map's edges by this much
    shin_clearance: bool = True       # no foothold that rests a shin on an edge
    # a foot due to touch down that is still above the map holds the gait clock (up to this long)
    # while it keeps reaching down at touchdown_reach_mps
    touchdown_hold_s: float = 0.15
    touchdown_reach_mps: float = 1.0
    # a command acts after the link's latency: the MPC plans from the state that far ahead and swing
    # set-points are taken that far along the swing; this is the latency assumed until the loop sets
    # ``MPCController.latency_s`` (from :class:`~quadrupedgpt.estimation.latency.LatencyEstimator`)
    latency_comp_s: float = 0.0


class MPCController:
    """Model-based controller implementing :class:`~quadrupedgpt.locomotion.controller.Controller`."""

    def __init__(self, config: MPCControllerConfig = MPCControllerConfig(),
                 ground_height: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
                 joint_damping: np.ndarray | None = None,
                 speed_limit: Callable[[RobotState, np.ndarray], float] | None = None):
        """``ground_height(x, y)``: an elevation map (vectorised, world frame). Without one the
        controller is blind and estimates the ground plane from its feet. ``joint_damping`` (12,)
        N m s/rad: the viscous damping of the robot's joints (a parameter of its model, e.g.
        ``SimGo2.joint_damping``), which the feed-forward torque compensates, τ += d q̇.
        ``speed_limit(state, v_world_xy)``: the most speed (m/s) the senses allow along the commanded
        velocity (``RobotSenses.speed_limit``: slower before unseen ground, a stop when the depth
        camera is stale); the command's v_x, v_y are scaled down to it, its yaw rate kept."""
        self.cfg = config
        self.ground_height = ground_height
        self.speed_limit = speed_limit
        self.joint_damping = np.zeros(12) if joint_damping is None else np.asarray(joint_damping, dtype=float)
        self.mpc = ConvexMPC(SRBModel(go2.TOTAL_MASS_KG, go2.INERTIA_BODY.copy()), config.mpc)
        self.clock = GaitClock()
        self.latency_s = config.latency_comp_s     # the link's latency, set by the loop as it measures it

    # -- Controller protocol ---------------------------------------------------------------------
    def reset(self, state: RobotState, params: BehaviorParams) -> None:
        self.clock = GaitClock(params.gait, params.step_freq_hz, phase=0.0)
        ground = state.foot_pos - np.array([0, 0, go2.FOOT_RADIUS_M])
        self.plane = GroundPlane(ground) if self.ground_height is None else MapGround(self.ground_height)
        self.plane.update(state.base_pos[:2], float(state.rpy[2]))
        self.swing_start = state.foot_pos.copy()
        self.prev_stance = np.ones(4, dtype=bool)
        self._awaiting_touchdown = np.zeros(4, dtype=bool)
        self.forces = np.zeros((4, 3))
        self.next_forces = np.zeros((4, 3))
        self.solved_stance = np.ones(4, dtype=bool)
        self._steps = 0
        self._hold_s = 0.0
        self._shift_sign = np.zeros(4)
        self._edge_s = 0.0
        self.foot_target = state.foot_pos.copy()

    def desired_contact(self) -> np.ndarray:
        return desired_contact(self.clock.foot_phases())

    def compute(self, state: RobotState, command: VelocityCommand, params: BehaviorParams) -> MotorCommand:
        cfg = self.cfg
        self.clock.gait, self.clock.freq_hz = params.gait, params.step_freq_hz
        height = self._reachable_height(params.body_height_m)
        stance = self.clock.in_stance()
        contact = state.foot_contact
        for leg in range(4):
            if not stance[leg] and self.prev_stance[leg]:
                self.swing_start[leg] = state.foot_pos[leg]
                self._awaiting_touchdown[leg] = True
            # the ground estimate takes a foot's position at its first real contact after a swing
            if self._awaiting_touchdown[leg] and contact[leg] and (stance[leg] or
                                                                  self.clock.swing_progress()[leg] > 0.5):
                self.plane.touchdown(leg, state.foot_pos[leg] - [0, 0, go2.FOOT_RADIUS_M], float(state.rpy[2]))
                self._awaiting_touchdown[leg] = False
        self.prev_stance = stance
        if self._hold_s > 0.0:
            # while the gait clock waits for a late foot, feet that have already landed stand
            stance = stance | (contact & (self.clock.swing_progress() > 0.85))

        yaw = float(state.rpy[2])
        c, s = np.cos(yaw), np.sin(yaw)
        v_cmd_w = np.array([c * command.vx - s * command.vy, s * command.vx + c * command.vy])
        if self.speed_limit is not None:
            speed, limit = float(np.hypot(*v_cmd_w)), self.speed_limit(state, v_cmd_w)
            if speed > limit:
                k = max(limit, 0.0) / speed
                command, v_cmd_w = replace(command, vx=command.vx * k, vy=command.vy * k), v_cmd_w * k
        solve = self._steps % cfg.mpc_period_steps == 0
        if solve:
            self._watch_edges(state, yaw)
        footholds = self._footholds(state, command, params, v_cmd_w, height, yaw)
        if solve:
            self.forces = self._solve_mpc(state, command, params, v_cmd_w, height, footholds, stance)
            self.next_forces = self.mpc.next_forces
            self.solved_stance = stance.copy()
        self._steps += 1

        tau, q_des, dq_des = np.zeros(12), state.q.copy(), np.zeros(12)
        kp, kd = np.zeros(12), np.zeros(12)
        progress = self.clock.swing_progress()
        t_swing = self.clock.swing_duration_s
        for leg in range(4):
            J = state.foot_jac[leg]
            sl = slice(3 * leg, 3 * leg + 3)
            if stance[leg]:
                # a foot that touched down since the last solve takes the force planned for the next step
                f = self.forces[leg] if self.solved_stance[leg] else self.next_forces[leg]
                tau[sl] = -J.T @ f - cfg.stance_kd * (J.T @ state.foot_vel[leg])
            else:
                pf = np.array([footholds[leg, 0], footholds[leg, 1],
                               float(self.plane.surface(*footholds[leg])) + go2.FOOT_RADIUS_M])
                profile = None
                if self.step_down_active and cfg.swing_clearance_m is not None:
                    profile = clearance_profile(self.ground_height, self.swing_start[leg], pf,
                                                foot_radius_m=go2.FOOT_RADIUS_M, margin_m=cfg.swing_clearance_m)
                ahead = min(progress[leg] + self.latency_s / t_swing, 1.0)      # where it acts
                p_des, v_des = swing_reference_clear(self.swing_start[leg], pf, ahead, t_swing,
                                                     params.swing_height_m, profile)
                if self._hold_s > 0.0 and not contact[leg]:     # touch-down is late: keep reaching down
                    p_des[2] -= cfg.touchdown_reach_mps * self._hold_s
                    v_des[2] = -cfg.touchdown_reach_mps
                self.foot_target[leg] = p_des
                q_des[sl], dq_des[sl] = self._swing_joints(state, leg, p_des, v_des)
                tau[sl] = state.joint_bias[sl]
                kp[sl], kd[sl] = cfg.swing_joint_kp, cfg.swing_joint_kd
        if self._late_touchdown(state, stance):
            self._hold_s += cfg.physics_dt_s
        else:
            self._hold_s = 0.0
            self.clock.advance(cfg.physics_dt_s)
        return MotorCommand(q=q_des, dq=dq_des, kp=kp, kd=kd, tau=tau + self.joint_damping * state.dq)

    @property
    def step_down_active(self) -> bool:
        """Whether the step-down aids are on (an edge was seen within ``edge_memory_s``)."""
        return self._edge_s > 0.0

    def _watch_edges(self, state: RobotState, yaw: float) -> None:
        """Step-down aids (swing clearance, shin-clear footholds, the touch-down hold) are on for
        ``edge_memory_s`` after the map shows an edge, a rise steeper than ``edge_slope`` within
        ``edge_lookahead_m`` ahead of a foot; smooth slopes and rough ground, which they would only
        disturb, keep the plain controller."""
        cfg = self.cfg
        self._edge_s = max(0.0, self._edge_s - cfg.mpc_period_steps * cfg.physics_dt_s)
        if self.ground_height is None:
            return
        d = np.array([np.cos(yaw), np.sin(yaw)])
        ds = np.arange(-0.05, cfg.edge_lookahead_m + 1e-9, 0.025)
        pts = state.foot_pos[:, None, :2] + ds[None, :, None] * d
        z = np.asarray(self.ground_height(pts[..., 0], pts[..., 1]), dtype=float)
        if np.max(np.abs(np.diff(z, axis=1))) > cfg.edge_slope * 0.025:
            self._edge_s = cfg.edge_memory_s

    def _late_touchdown(self, state: RobotState, stance: np.ndarray) -> bool:
        """Whether a foot due to touch down at this step is still clearly above the mapped ground."""
        cfg = self.cfg
        if (self.ground_height is None or cfg.touchdown_hold_s <= 0 or self._hold_s >= cfg.touchdown_hold_s
                or not self.step_down_active):
            return False
        landing = ~stance & self.clock.in_stance(cfg.physics_dt_s) & ~state.foot_contact
        if not landing.any():
            return False
        feet = state.foot_pos[landing]
        ground = np.asarray(self.ground_height(feet[:, 0], feet[:, 1]), dtype=float)
        return bool(np.any(feet[:, 2] - go2.FOOT_RADIUS_M - ground > 0.015))

    # -- pieces ----------------------------------------------------------------------------------
    def _swing_joints(self, state: RobotState, leg: int, p_des: np.ndarray,
                      v_des: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Joint set-points of a swing leg: the inverse kinematics q* of the swing reference and
        q̇* = J⁻¹ (v* − v_base-induced); the motor drivers track them with PD (``swing_joint_kp``,
        ``swing_joint_kd``) on top of the gravity/Coriolis feed-forward."""
        sl = slice(3 * leg, 3 * leg + 3)
        J = state.foot_jac[leg]
        p_leg = state.base_rot.T @ (p_des - state.base_pos) - go2.HIP_OFFSETS[leg]
        q_des = go2.leg_ik(leg, p_leg)
        v_rel = v_des - (state.foot_vel[leg] - J @ state.dq[sl])
        try:
            dq_des = np.linalg.solve(J, v_rel)
        except np.linalg.LinAlgError:
            dq_des = np.zeros(3)
        return q_des, np.minimum(np.maximum(dq_des, -30.0), 30.0)

    def _predict(self, x0: np.ndarray, state: RobotState, stance: np.ndarray, dt: float) -> np.ndarray:
        """The single-rigid-body state ``dt`` ahead under the forces now applied by the standing feet
        (a command sent now acts that much later): constant accelerations over ``dt``."""
        f = self.forces * stance[:, None]
        com = x0[3:6]
        acc = f.sum(axis=0) / go2.TOTAL_MASS_KG - np.array([0.0, 0.0, 9.81])
        R = state.base_rot
        torque = np.cross(state.foot_pos - com, f).sum(axis=0)
        ang_acc = R @ np.linalg.solve(go2.INERTIA_BODY, R.T @ torque)
        out = x0.copy()
        out[3:6] += x0[9:12] * dt + 0.5 * acc * dt * dt
        out[9:12] += acc * dt
        w = x0[6:9] + 0.5 * ang_acc * dt
        c, s = np.cos(x0[2]), np.sin(x0[2])
        out[0:3] += np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]]) @ w * dt
        out[6:9] += ang_acc * dt
        return out

    def _reachable_height(self, h: float) -> float:
        clipped = min(max(float(h), go2.MIN_BODY_HEIGHT_M), go2.MAX_BODY_HEIGHT_M)
        if clipped != h and h not in _WARNED_HEIGHTS:    # once per value and process
            _WARNED_HEIGHTS.add(h)
            log.warning("body height %.3f m is outside what the Go2's legs can hold while walking "
                        "(%.2f..%.2f m); using %.3f m", h, go2.MIN_BODY_HEIGHT_M, go2.MAX_BODY_HEIGHT_M,
                        clipped)
        return clipped

    def _footholds(self, state: RobotState, command: VelocityCommand, params: BehaviorParams,
                   v_cmd_w: np.ndarray, height: float, yaw: float) -> np.ndarray:
        """(4, 2) world xy touch-down targets of each foot's next (or current) swing."""
        nominal = np.column_stack([go2.HIP_OFFSETS[:, 0], go2.LEG_SIDE * params.stance_width_m / 2])
        t_left = (1.0 - self.clock.swing_progress()) * self.clock.swing_duration_s
        # heading of the body at each foot's touch-down, and its hip there
        yaw_td = yaw + command.wz * t_left
        c, s = np.cos(yaw_td), np.sin(yaw_td)
        hip_td = state.base_pos[:2] + np.column_stack([c * nominal[:, 0] - s * nominal[:, 1],
                                                       s * nominal[:, 0] + c * nominal[:, 1]])
        hip_td += v_cmd_w * t_left[:, None]
        nominal_td = raibert_foothold(hip_td, state.base_lin_vel[:2], v_cmd_w, command.wz,
                                      self.clock.stance_duration_s, height, self.cfg.foothold_gain)
        if self.ground_height is None:
            return nominal_td
        if self.cfg.shin_clearance and self.step_down_active:
            # a swing keeps to the side of an edge it chose in its first third
            prefer = np.where(self.clock.swing_progress() > 0.33, self._shift_sign, 0.0)
            nominal_td, sign = shin_clear_footholds(self.ground_height, nominal_td, yaw, prefer=prefer)
            self._shift_sign = np.where(prefer == 0, sign, self._shift_sign)
        if not self.cfg.adapt_footholds:
            return nominal_td
        return adapt_footholds(self.ground_height, nominal_td)

    def _solve_mpc(self, state: RobotState, command: VelocityCommand, params: BehaviorParams,
                   v_cmd_w: np.ndarray, height: float, footholds: np.ndarray, stance: np.ndarray) -> np.ndarray:
        mcfg = self.cfg.mpc
        n, dt = mcfg.horizon, mcfg.dt_s
        R = state.base_rot
        com = state.base_pos + R @ go2.COM_OFFSET_BODY
        rpy = state.rpy
        x0 = np.concatenate([rpy, com, R @ state.base_ang_vel, state.base_lin_vel])
        if self.latency_s > 0:
            x0 = self._predict(x0, state, stance, self.latency_s)
        k = np.arange(1, n + 1)[:, None]
        self.plane.update(state.base_pos[:2], float(rpy[2]))
        pitch_t, roll_t = self.plane.pitch_roll(rpy[2])
        g = self.cfg.terrain_pitch_gain
        xref = np.zeros((n, 12))
        xref[:, 0] = self.cfg.terrain_roll_gain * roll_t
        xref[:, 1] = params.body_pitch_rad + g * pitch_t
        xref[:, 2] = rpy[2] + command.wz * k[:, 0] * dt
        xref[:, 3:5] = com[:2] + v_cmd_w * k * dt
        ground = np.array([self.plane.height(x, y) for x, y in xref[:, 3:5]])
        xref[:, 5] = ground + height + go2.COM_OFFSET_BODY[2]
        xref[:, 8] = command.wz
        xref[:, 9:11] = v_cmd_w
        schedule = self.clock.contact_schedule(n, dt)
        # feet that stand although the clock has them swinging (landed during a touch-down hold)
        for leg in np.flatnonzero(stance & ~schedule[0]):
            first = int(np.argmax(schedule[:, leg])) if schedule[:, leg].any() else n
            schedule[:first, leg] = True
        # foot positions over the horizon: stance feet stay, swinging feet land on their footholds
        feet = np.broadcast_to(state.foot_pos, (n, 4, 3)).copy()
        for leg in range(4):
            td = np.array([*footholds[leg], float(self.plane.surface(*footholds[leg]))])
            landed = np.cumsum(~schedule[:, leg]) > 0 if schedule[0, leg] else np.ones(n, bool)
            feet[landed & schedule[:, leg], leg] = td
        r_feet = feet - xref[:, None, 3:6]
        plane_n = self.plane.normal()
        if self.ground_height is None or self.cfg.local_normal_m is None:
            self.mpc.set_ground_normal(plane_n)           # one pyramid, about the plane, for every foot
            return self.mpc.solve(x0, xref, r_feet, schedule)
        normals = map_normals(self.ground_height, feet[..., :2], self.cfg.local_normal_m)
        # a foot on a tread under a tilted body plane (stairs, the top of a drop) keeps the plane's
        slope = np.hypot(normals[..., 0], normals[..., 1]) / normals[..., 2]
        tread = slope < np.hypot(plane_n[0], plane_n[1]) / plane_n[2] - self.cfg.tread_margin
        return self.mpc.solve(x0, xref, r_feet, schedule, np.where(tread[..., None], plane_n, normals))

