"""A Rerun recording of a run (``run --rerun OUT.rrd``), for a roboticist to open in the Rerun viewer.

What it holds (entity paths), on the ``sim_time`` timeline (robot time, s):

- ``world/scene/...``: the room's geometry (walls, objects, patches) once, static;
- ``world/robot/<body>``: every body of the Go2 with its 3D pose at each frame, its geoms (boxes,
  spheres, capsules, cylinders drawn as capsules) static underneath: the robot's model, moving;
- ``world/robot/base/head_camera``: the head RGB-D camera's frustum (a pinhole with its intrinsics) and,
  at ``camera_hz``, its colour and depth images;
- ``world/maps/semantic``, ``world/maps/cost``: after each navigate_to, the instance map and the cost
  map as textured quads lying on the floor where the map is;
- ``world/paths/planned``, ``world/paths/walked``: the last plan's path and the walked trajectory;
- ``timeline/contact/<leg>``, ``timeline/base_height_m``: foot contacts (the gait's phase as it
  happens: 1 in stance, 0 in swing) and the base height, as scalars;
- ``timeline/skills``: a text log entry when each skill starts and ends, with its outcome;
- ``camera/overview``: the overview video frame (the MP4's picture), JPEG, at ``camera_hz``.

Rerun ``rerun-sdk >= 0.23`` (``rr.set_time(..., duration=)``, ``rr.Scalars``).
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

LEGS = ("FL", "FR", "RL", "RR")


def _quat_xyzw(wxyz: np.ndarray) -> list[float]:
    w, x, y, z = (float(v) for v in wxyz)
    return [x, y, z, w]


def _rgba(model: mujoco.MjModel, g: int) -> list[int]:
    rgba = model.mat_rgba[model.geom_matid[g]] if model.geom_matid[g] >= 0 else model.geom_rgba[g]
    return [int(round(255 * float(v))) for v in rgba]


def _shape(rr: Any, model: mujoco.MjModel, g: int) -> Any | None:
    """The Rerun archetype of geom ``g`` in its own frame (None for planes, height fields, meshes)."""
    size, colour = model.geom_size[g], [_rgba(model, g)]
    kind = model.geom_type[g]
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        return rr.Boxes3D(half_sizes=[size[:3]], colors=colour, fill_mode="solid")
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        return rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], colors=colour, fill_mode="solid")
    if kind in (mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_CYLINDER):
        return rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]], translations=[[0, 0, -size[1]]], colors=colour)
    if kind == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
        return rr.Ellipsoids3D(half_sizes=[size[:3]], colors=colour, fill_mode="solid")
    return None


def blueprint(rr: Any, world: Any = None) -> Any:
    """The viewer layout: the 3D world large on the left (seen from the south, 55 degrees down, where
    the viewer can set the eye); the overview video, the head camera and the timelines (contacts, base
    height, skills) on the right."""
    rrb = rr.blueprint
    eye: dict[str, Any] = {}
    if world is not None and hasattr(rrb, "EyeControls3D"):
        lo, hi = (np.asarray(b, float) for b in world.bounds)
        cx, cy = (lo + hi) / 2
        span = float(max(hi - lo))
        eye["eye_controls"] = rrb.EyeControls3D(position=[cx, cy - 0.75 * span, 1.05 * span],
                                                look_target=[cx, cy, 0.0], eye_up=[0, 0, 1])
    return rrb.Blueprint(rrb.Horizontal(
        rrb.Spatial3DView(origin="/world", name="world (robot, maps, paths)", **eye),
        rrb.Vertical(rrb.Spatial2DView(origin="/camera/overview", name="overview"),
                     rrb.Spatial2DView(origin="/world/robot/base/head_camera", name="head camera"),
                     rrb.TimeSeriesView(origin="/timeline", name="foot contacts, base height"),
                     rrb.TextLogView(origin="/timeline/skills", name="skills")),
        column_shares=[3, 2]), collapse_panels=True)


class RerunRecorder:
    """Logs a :class:`~quadrupedgpt.agent.session.SimSession` into a Rerun recording at ``path``."""

    def __init__(self, rr: Any, sim: Any, world: Any, path: str, camera_hz: float = 2.0) -> None:
        self.rr, self.sim, self.world, self.path = rr, sim, world, path
        self.camera_hz = camera_hz
        model = sim.model
        self.robot_bodies = [b for b in range(1, model.nbody) if model.body_rootid[b] == model.body_rootid[sim.base_id]]
        self._camera: Any = None
        self._last_camera_s = -1e9

    # -- set-up ----------------------------------------------------------------------------------
    def start(self) -> None:
        rr, model = self.rr, self.sim.model
        rr.init("quadrupedgpt", spawn=False)
        rr.save(self.path, default_blueprint=blueprint(rr, self.world))
        rr.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        for g in range(model.ngeom):
            body = int(model.geom_bodyid[g])
            if model.geom_group[g] >= 3:                        # collision-only copies
                continue
            shape = _shape(rr, model, g)
            if shape is None:
                continue
            base = f"world/robot/{self._body_name(body)}" if body in self.robot_bodies else "world/scene"
            entity = f"{base}/g{g}"
            if body in self.robot_bodies:
                rr.log(entity, rr.Transform3D(translation=model.geom_pos[g], quaternion=_quat_xyzw(model.geom_quat[g])),
                       static=True)
            else:
                data = self.sim.data
                rot = np.empty(4)
                mujoco.mju_mat2Quat(rot, data.geom_xmat[g])
                rr.log(entity, rr.Transform3D(translation=data.geom_xpos[g], quaternion=_quat_xyzw(rot)), static=True)
            rr.log(entity, shape, static=True)
        self._log_camera_model()

    def _body_name(self, b: int) -> str:
        return self.sim.model.body(b).name or f"body{b}"

    def _log_camera_model(self) -> None:
        rr, model = self.rr, self.sim.model
        cid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, "head_rgbd")
        if cid < 0:
            return
        from quadrupedgpt.perception.camera import Camera

        self._camera = Camera(model, None, width=160, height=120, camera="head_rgbd")
        k = self._camera.intrinsics
        entity = f"world/robot/{self._body_name(int(model.cam_bodyid[cid]))}/head_camera"
        rr.log(entity, rr.Transform3D(translation=model.cam_pos[cid], quaternion=_quat_xyzw(model.cam_quat[cid])),
               static=True)
        rr.log(entity, rr.Pinhole(focal_length=[k.fx, k.fy], principal_point=[k.cx, k.cy],
                                  resolution=[k.width, k.height], camera_xyz=rr.ViewCoordinates.RUB), static=True)
        self._camera_entity = entity

    # -- per frame -------------------------------------------------------------------------------
    def wants_frame(self) -> bool:
        """Whether the next :meth:`on_step` logs images (the overview frame need not be rendered else)."""
        return float(self.sim.time_s) - self._last_camera_s >= 1.0 / self.camera_hz

    def on_step(self, frame: np.ndarray | None) -> None:
        rr, sim = self.rr, self.sim
        t = float(sim.time_s)
        rr.set_time("sim_time", duration=t)
        data = sim.data
        for b in self.robot_bodies:
            rr.log(f"world/robot/{self._body_name(b)}",
                   rr.Transform3D(translation=data.xpos[b], quaternion=_quat_xyzw(data.xquat[b])))
        state = sim.state()
        for leg, touching in zip(LEGS, state.foot_contact):
            rr.log(f"timeline/contact/{leg}", rr.Scalars([float(touching)]))
        rr.log("timeline/base_height_m", rr.Scalars([float(state.base_pos[2])]))
        due = t - self._last_camera_s >= 1.0 / self.camera_hz
        if frame is not None and due:
            rr.log("camera/overview", rr.Image(frame).compress(jpeg_quality=80))
        if self._camera is not None and due:
            self._last_camera_s = t
            shot = self._camera.render(data)
            rr.log(f"{self._camera_entity}/rgb", rr.Image(shot.rgb))
            depth = np.nan_to_num(np.asarray(shot.depth, np.float32), nan=0.0)
            rr.log(f"{self._camera_entity}/depth", rr.DepthImage(depth, meter=1.0))

    # -- events ----------------------------------------------------------------------------------
    def on_event(self, event: dict[str, Any], navigation: Any = None) -> None:
        """A trace event: skills go to the skills timeline; after a navigate_to, its maps and paths."""
        if event.get("kind") != "skill":
            return
        rr = self.rr
        name, start, end = event.get("name"), event.get("start_s"), event.get("end_s")
        if start is not None:
            rr.set_time("sim_time", duration=float(start))
            rr.log("timeline/skills", rr.TextLog(f"start {name} ({event.get('role')})", level="INFO"))
        if end is not None:
            rr.set_time("sim_time", duration=float(end))
            ok = event.get("ok")
            rr.log("timeline/skills", rr.TextLog(f"end {name}: {'ok' if ok else 'FAILED ' + str(event.get('reason'))}",
                                                 level="INFO" if ok else "WARN"))
            if name == "navigate_to" and navigation is not None and navigation.last is not None:
                self.log_navigation(navigation.last)

    def log_navigation(self, result: Any) -> None:
        """The instance map and cost map as textured quads on the floor, the planned and walked paths."""
        from quadrupedgpt.mapping.pictures import semantic_rgb

        rr = self.rr
        imap = result.loop.mapper.map
        geo = imap.geometry
        m = geo.size_cells
        corners_rc = np.array([[-0.5, -0.5], [-0.5, m - 0.5], [m - 0.5, m - 0.5], [m - 0.5, -0.5]])
        xy = geo.rc_to_world(corners_rc)
        uv = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]     # image row 0 is map row 0 (south)
        step = result.outcome.last_step
        layers = {"semantic": (semantic_rgb(imap), 0.005)}
        if step is not None and step.cost_map is not None:
            cost = np.nan_to_num(np.asarray(step.cost_map.cost, float), nan=1.0)
            grey = (255 * (1.0 - np.clip(cost, 0.0, 1.0))).astype(np.uint8)
            layers["cost"] = (np.stack([grey, grey, grey], axis=-1), 0.01)
        for name, (image, z) in layers.items():
            verts = np.column_stack([xy, np.full(4, z)])
            rr.log(f"world/maps/{name}", rr.Mesh3D(vertex_positions=verts, triangle_indices=[[0, 1, 2], [0, 2, 3]],
                                                   vertex_texcoords=uv, albedo_texture=image))
        if step is not None and step.plan is not None and step.plan.path_rc is not None:
            path = geo.rc_to_world(np.asarray(step.plan.path_rc, float))
            rr.log("world/paths/planned", rr.LineStrips3D([np.column_stack([path, np.full(len(path), 0.03)])],
                                                          colors=[[40, 120, 255]], radii=[0.02]))
        track = np.asarray(result.monitor.track.trajectory, float)
        if len(track):
            rr.log("world/paths/walked", rr.LineStrips3D([np.column_stack([track[:, 1:3], np.full(len(track), 0.04)])],
                                                         colors=[[255, 80, 40]], radii=[0.02]))
