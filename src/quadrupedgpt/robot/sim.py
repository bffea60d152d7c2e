"""The simulated Go2 in MuJoCo, implementing :class:`~quadrupedgpt.robot.base.Robot`.

``SimGo2`` owns an ``MjModel``/``MjData`` built from the project's own Go2 model (or the official
menagerie model, see :func:`go2_spec`) plus a ground (a terrain's ``add_to_spec`` or a plane).
Joint order is FL, FR, RL, RR x (hip, thigh, calf) in every array it hands out.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path
from typing import Any, Callable

import mujoco
import numpy as np

from quadrupedgpt.errors import ConfigError, RobotError
from quadrupedgpt.robot.base import JOINT_NAMES, LEGS, RobotState

FOOT_RADIUS_M = 0.022
HOME_Q = np.tile([0.0, 0.9, -1.8], 4)


def own_model_path() -> Path:
    return Path(str(resources.files("quadrupedgpt.robot") / "assets" / "go2.xml"))


def go2_spec(source: str = "own") -> mujoco.MjSpec:
    """The Go2 as an ``MjSpec``. ``source``: "own" (the project's model) or "menagerie" (the official
    model from ``$MENAGERIE_ROOT/unitree_go2/go2.xml``; nothing is downloaded)."""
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
        spec.option.timestep = 0.005
        return spec
    raise ConfigError(f"unknown model source {source!r}; allowed: own, menagerie")


def _add_plane(spec: mujoco.MjSpec) -> None:
    spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05],
                            rgba=[0.35, 0.45, 0.5, 1])
    spec.worldbody.add_light(pos=[0, 0, 3], dir=[0, 0, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)


def build_model(terrain: Any = None, source: str = "own",
                add_scene: Callable[[mujoco.MjSpec], None] | None = None) -> mujoco.MjModel:
    """Compile the Go2 on a terrain (an object with ``add_to_spec(spec)``), or on a plane."""
    spec = go2_spec(source)
    if add_scene is not None:
        add_scene(spec)
    elif terrain is not None:
        terrain.add_to_spec(spec)
    else:
        _add_plane(spec)
    return spec.compile()


class SimGo2:
    """MuJoCo Go2 with torque control. ``control_dt_s`` is the physics timestep (0.005 s)."""

    def __init__(self, model: mujoco.MjModel, start_pos: tuple[float, float, float] = (0.0, 0.0, 0.0)):
        self.model = model
        self.data = mujoco.MjData(model)
        self.control_dt_s = float(model.opt.timestep)
        m = model
        jids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{n}_joint") for n in JOINT_NAMES]
        if min(jids) < 0:
            raise RobotError("model lacks Go2 joints named like FL_hip_joint")
        self._qadr = np.array([m.jnt_qposadr[j] for j in jids])
        self._dadr = np.array([m.jnt_dofadr[j] for j in jids])
        # actuator for each joint in our order (the menagerie model orders its motors FR, FL, RR, RL)
        act_of_joint = {int(m.actuator_trnid[a, 0]): a for a in range(m.nu)}
        self._act = np.array([act_of_joint[j] for j in jids])
        self.torque_limits = m.actuator_ctrlrange[self._act, 1].copy()
        self.joint_ranges = m.jnt_range[jids].copy()
        self.base_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "base")
        self.foot_geoms = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, leg) for leg in LEGS])
        self.foot_bodies = m.geom_bodyid[self.foot_geoms]
        self._foot_offset = m.geom_pos[self.foot_geoms].copy()   # in the calf frame
        self._foot_slot = {int(g): i for i, g in enumerate(self.foot_geoms)}
        robot_bodies = set(range(self.base_id, m.nbody))
        self._robot_geom = np.isin(m.geom_bodyid, list(robot_bodies))
        self._base_geoms = set(np.where(m.geom_bodyid == self.base_id)[0].tolist())
        self.total_mass = float(m.body_subtreemass[self.base_id])
        self._jac = np.zeros((3, m.nv))
        self._force6 = np.zeros(6)
        self.start_pos = np.asarray(start_pos, dtype=float)
        self.reset()

    # -- lifecycle -------------------------------------------------------------------------------
    def reset(self, q: np.ndarray | None = None, base_height_m: float | None = None,
              yaw_rad: float = 0.0) -> None:
        """Stand the robot at ``start_pos`` with joint angles ``q`` (default the home pose), its feet on
        the ground at z = start_pos[2]."""
        mujoco.mj_resetData(self.model, self.data)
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
        b = self.foot_bodies[i]
        return self.data.xpos[b] + self.data.xmat[b].reshape(3, 3) @ self._foot_offset[i]

    # -- Robot protocol --------------------------------------------------------------------------
    def apply_torques(self, tau: np.ndarray) -> None:
        tau = np.asarray(tau, dtype=float)
        if tau.shape != (12,) or not np.all(np.isfinite(tau)):
            raise RobotError(f"torques must be 12 finite numbers (FL, FR, RL, RR x hip, thigh, calf), got {tau!r}")
        self.data.ctrl[self._act] = np.clip(tau, -self.torque_limits, self.torque_limits)

    def step(self) -> None:
        mujoco.mj_step(self.model, self.data)

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    def state(self) -> RobotState:
        m, d = self.model, self.data
        rot = d.xmat[self.base_id].reshape(3, 3).copy()
        foot_pos = np.empty((4, 3))
        foot_vel = np.empty((4, 3))
        jac = np.empty((4, 3, 3))
        for i in range(4):
            p = self._foot_world(i)
            foot_pos[i] = p
            mujoco.mj_jac(m, d, self._jac, None, p, self.foot_bodies[i])
            foot_vel[i] = self._jac @ d.qvel
            jac[i] = self._jac[:, self._dadr[3 * i:3 * i + 3]]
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

    def body_contact(self) -> bool:
        """True when a base geom touches anything outside the robot (a fall in legged_gym terms)."""
        d = self.data
        for k in range(d.ncon):
            g1, g2 = int(d.contact[k].geom1), int(d.contact[k].geom2)
            if (g1 in self._base_geoms and not self._robot_geom[g2]) or \
               (g2 in self._base_geoms and not self._robot_geom[g1]):
                return True
        return False
