"""The simulated Go2 in MuJoCo, implementing :class:`~quadrupedgpt.robot.base.Robot`.

``SimGo2`` owns an ``MjModel``/``MjData`` built from the project's own Go2 model (or the official
menagerie model, see :func:`go2_spec`) plus a ground (a terrain's ``add_to_spec`` or a plane).
Joint order is FL, FR, RL, RR x (hip, thigh, calf) in every array it hands out.
"""

from __future__ import annotations

import collections
import os
from importlib import resources
from pathlib import Path
from typing import Any, Callable

import mujoco
import numpy as np

from quadrupedgpt.errors import ConfigError, RobotError
from quadrupedgpt.robot.base import RobotState
from quadrupedgpt.robot.command import MotorCommand
from quadrupedgpt.robot.depth_camera import DepthCameraConfig, add_depth_camera
from quadrupedgpt.robot.dynamics import Dynamics, apply_to_spec
from quadrupedgpt.robot.kinematics import FootKinematics
from quadrupedgpt.robot.sensors import add_imu_sensors
from quadrupedgpt.robot.variants import VARIANTS, parse_model

FOOT_RADIUS_M = 0.022
CONTROL_DT_S = 0.005       # the controller's period (200 Hz): one SimGo2.step
PHYSICS_DT_S = 0.0025      # MuJoCo's timestep: two physics steps per control step
HOME_Q = np.tile([0.0, 0.9, -1.8], 4)


def own_model_path() -> Path:
    return Path(str(resources.files("quadrupedgpt.robot") / "assets" / "go2.xml"))


def go2_spec(source: str = "own") -> mujoco.MjSpec:
    """The Go2 as an ``MjSpec``, with its IMU's gyro and accelerometer (:func:`add_imu_sensors`).
    ``source``: "own" (the project's model) or "menagerie" (the official model from
    ``$MENAGERIE_ROOT/unitree_go2/go2.xml``; nothing is downloaded), optionally with model variants
    after a colon (:mod:`.variants`: ``"own:official-foot-solimp"``)."""
    name, variants = parse_model(source)
    spec = _load_spec(name)
    for v in variants:
        VARIANTS[v](spec)
    add_imu_sensors(spec)
    return spec


def _load_spec(source: str) -> mujoco.MjSpec:
    if source == "own":
        return mujoco.MjSpec.from_file(str(own_model_path()))
    if source == "menagerie":
        root = os.environ.get("MENAGERIE_ROOT")
        if not root:
            raise ConfigError("model source 'menagerie' needs MENAGERIE_ROOT: a folder that holds "
                              "unitree_go2/go2.xml (a clone of mujoco_menagerie)")
        path = Path(root) / "unitree_go2" / "go2.xml"
        if not path.is_file():
            raise ConfigError(f"MENAGERIE_ROOT has no unitree_go2/go2.xml (looked for {path})")
        spec = mujoco.MjSpec.from_file(str(path))
        spec.option.timestep = PHYSICS_DT_S
        return spec
    raise ConfigError(f"unknown model source {source!r}; allowed: own, menagerie")


def _add_plane(spec: mujoco.MjSpec) -> None:
    spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05],
                            rgba=[0.35, 0.45, 0.5, 1])
    spec.worldbody.add_light(pos=[0, 0, 3], dir=[0, 0, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)


def build_model(terrain: Any = None, source: str = "own",
                add_scene: Callable[[mujoco.MjSpec], None] | None = None,
                dynamics: Dynamics | None = None,
                depth_camera: DepthCameraConfig | None = DepthCameraConfig()) -> mujoco.MjModel:
    """Compile the Go2 on a terrain (an object with ``add_to_spec(spec)``), or on a plane, with its
    mapping depth camera (``robot.depth_camera``; None: without); with ``dynamics``, the varied foot
    friction, payload and motor strength (:mod:`.dynamics`)."""
    spec = go2_spec(source)
    if dynamics is not None:
        apply_to_spec(spec, dynamics)
    if depth_camera is not None:
        add_depth_camera(spec, depth_camera)
    if add_scene is not None:
        add_scene(spec)
    elif terrain is not None:
        terrain.add_to_spec(spec)
    else:
        _add_plane(spec)
    return spec.compile()


class SimGo2:
    """MuJoCo Go2 with torque control. ``control_dt_s`` (5 ms) is the controller's period: one
    :meth:`step` runs ``control_dt_s / timestep`` physics steps, the motor drivers closing the command's
    PD loop at each.
    ``latency_steps``: a command reaches the motor drivers that many physics steps after
    :meth:`apply_command` (the first command fills the queue); the drivers close its PD loop at every
    physics step."""

    def __init__(self, model: mujoco.MjModel, start_pos: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 latency_steps: int = 0):
        if isinstance(latency_steps, bool) or not isinstance(latency_steps, int) or not 0 <= latency_steps <= 100:
            raise ConfigError(f"latency_steps must be an integer in [0, 100], got {latency_steps!r}")
        self.latency_steps = latency_steps
        self._queue: collections.deque[MotorCommand] = collections.deque(maxlen=latency_steps + 1)
        self._command = MotorCommand.torques(np.zeros(12))
        self.model = model
        self.data = mujoco.MjData(model)
        self.control_dt_s = CONTROL_DT_S
        self.substeps = int(round(CONTROL_DT_S / model.opt.timestep))
        if self.substeps < 1 or abs(self.substeps * model.opt.timestep - CONTROL_DT_S) > 1e-9:
            raise RobotError(f"the model's timestep {model.opt.timestep} s must divide the control period "
                             f"{CONTROL_DT_S} s")
        m = model
        self._feet = FootKinematics(m)
        jids = self._feet.joint_ids
        self._qadr, self._dadr = self._feet.qadr, self._feet.dadr
        # actuator for each joint in our order (the menagerie model orders its motors FR, FL, RR, RL)
        act_of_joint = {int(m.actuator_trnid[a, 0]): a for a in range(m.nu)}
        self._act = np.array([act_of_joint[j] for j in jids])
        self.torque_limits = m.actuator_ctrlrange[self._act, 1].copy()
        self.joint_ranges = m.jnt_range[jids].copy()
        self.joint_damping = m.dof_damping[self._dadr].copy()     # N m s/rad, a parameter of the model
        self.base_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "base")
        self.foot_geoms, self.foot_bodies = self._feet.foot_geoms, self._feet.foot_bodies
        self._foot_slot = {int(g): i for i, g in enumerate(self.foot_geoms)}
        robot_bodies = set(range(self.base_id, m.nbody))
        self._robot_geom = np.isin(m.geom_bodyid, list(robot_bodies))
        # the geoms whose touching the ground is a fall: the base's (hips, thighs and calves graze slopes
        # and step edges while the robot walks upright; tilt and base height catch a fall onto them)
        self._fall_geoms = m.geom_bodyid == self.base_id
        # geoms that are obstacles (furniture, walls), not ground: touching them is a collision
        self.obstacle_geoms = np.zeros(m.ngeom, bool)
        self.total_mass = float(m.body_subtreemass[self.base_id])
        self._force6 = np.zeros(6)
        self.start_pos = np.asarray(start_pos, dtype=float)
        self.reset()

    # -- lifecycle -------------------------------------------------------------------------------
    def reset(self, q: np.ndarray | None = None, base_height_m: float | None = None,
              yaw_rad: float = 0.0) -> None:
        """Stand the robot at ``start_pos`` with joint angles ``q`` (default the home pose), its feet on
        the ground at z = start_pos[2]."""
        mujoco.mj_resetData(self.model, self.data)
        self._queue.clear()
        self._command = MotorCommand.torques(np.zeros(12))
        q = HOME_Q if q is None else np.asarray(q, dtype=float)
        self.data.qpos[self._qadr] = q
        self.data.qpos[3:7] = [np.cos(yaw_rad / 2), 0, 0, np.sin(yaw_rad / 2)]
        self.data.qpos[0:3] = [self.start_pos[0], self.start_pos[1], 1.0]
        mujoco.mj_kinematics(self.model, self.data)
        lowest = min(self._foot_world(i)[2] for i in range(4)) - FOOT_RADIUS_M
        z = 1.0 - lowest + self.start_pos[2] if base_height_m is None else self.start_pos[2] + base_height_m
        self.data.qpos[2] = z + 0.002
        mujoco.mj_forward(self.model, self.data)

    def _foot_world(self, i: int) -> np.ndarray:
        return self._feet.foot_world(self.data, i)

    # -- Robot protocol --------------------------------------------------------------------------
    def apply_torques(self, tau: np.ndarray) -> None:
        tau = np.asarray(tau, dtype=float)
        if tau.shape != (12,) or not np.all(np.isfinite(tau)):
            raise RobotError(f"torques must be 12 finite numbers (FL, FR, RL, RR x hip, thigh, calf), got {tau!r}")
        self.apply_command(MotorCommand.torques(tau))

    def apply_command(self, command: MotorCommand) -> None:
        """Send a motor command; it reaches the drivers ``latency_steps`` physics steps later, and they
        close its PD loop on the joints at every physics step (clipped to ``torque_limits``)."""
        if self.latency_steps:
            if not self._queue:
                self._queue.extend([command] * self.latency_steps)
            self._queue.append(command)
            command = self._queue[0]
        self._command = command
        self._drive()

    def _drive(self) -> None:
        d = self.data
        tau = self._command.torque(d.qpos[self._qadr], d.qvel[self._dadr])
        d.ctrl[self._act] = np.clip(tau, -self.torque_limits, self.torque_limits)

    def step(self) -> None:
        for _ in range(self.substeps):
            self._drive()
            mujoco.mj_step(self.model, self.data)

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    def state(self) -> RobotState:
        d = self.data
        rot = d.xmat[self.base_id].reshape(3, 3).copy()
        foot_pos, foot_vel, jac = self._feet.feet(d)
        return RobotState(
            time_s=float(d.time),
            base_pos=d.qpos[0:3].copy(),
            base_quat=d.qpos[3:7].copy(),
            base_rot=rot,
            base_lin_vel=d.qvel[0:3].copy(),
            base_ang_vel=d.qvel[3:6].copy(),
            q=d.qpos[self._qadr].copy(),
            dq=d.qvel[self._dadr].copy(),
            foot_pos=foot_pos,
            foot_vel=foot_vel,
            foot_force=self.foot_forces(),
            foot_jac=jac,
            joint_bias=d.qfrc_bias[self._dadr].copy(),
        )

    # -- contacts --------------------------------------------------------------------------------
    def foot_forces(self) -> np.ndarray:
        """(4, 3) world-frame contact force acting on each foot."""
        out = np.zeros((4, 3))
        d = self.data
        for k in range(d.ncon):
            c = d.contact[k]
            slot, sign = self._foot_slot.get(int(c.geom2)), 1.0
            if slot is None:
                slot, sign = self._foot_slot.get(int(c.geom1)), -1.0
                if slot is None:
                    continue
            mujoco.mj_contactForce(self.model, d, k, self._force6)
            out[slot] += sign * (c.frame.reshape(3, 3).T @ self._force6[:3])
        return out

    def set_obstacles(self, geoms: np.ndarray) -> None:
        """Mark geoms (a bool mask over the model's geoms) as obstacles (furniture, walls): the body
        touching them is a collision, not a fall (:meth:`body_contact` ignores them)."""
        mask = np.asarray(geoms, bool)
        if mask.shape != (self.model.ngeom,):
            raise RobotError(f"obstacle mask needs shape ({self.model.ngeom},), got {mask.shape}")
        self.obstacle_geoms = mask & ~self._robot_geom

    def body_contact(self) -> bool:
        """True when the base rests on the ground or terrain (anything outside the robot that is not an
        obstacle, see :meth:`set_obstacles`) through a contact whose normal is nearer vertical than 60
        degrees: a fall in legged_gym terms. Touching furniture or a wall, or the side of a raised
        walkable thing (the bed's edge, a stair's riser), is a collision, not a fall."""
        d = self.data
        for k in range(d.ncon):
            c = d.contact[k]
            g1, g2 = int(c.geom1), int(c.geom2)
            if ((self._fall_geoms[g1] and not self._robot_geom[g2] and not self.obstacle_geoms[g2]) or
                    (self._fall_geoms[g2] and not self._robot_geom[g1] and not self.obstacle_geoms[g1])) \
                    and abs(c.frame[2]) > 0.5:
                return True
        return False

    def obstacle_contact(self) -> bool:
        """True when any robot geom touches an obstacle (see :meth:`set_obstacles`)."""
        d = self.data
        for k in range(d.ncon):
            g1, g2 = int(d.contact[k].geom1), int(d.contact[k].geom2)
            if (self._robot_geom[g1] and self.obstacle_geoms[g2]) or (self._robot_geom[g2] and self.obstacle_geoms[g1]):
                return True
        return False
