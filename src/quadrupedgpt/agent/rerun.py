"""A Rerun recording of a run (``run --rerun OUT.rrd``), for a roboticist to open in the Rerun viewer.

What it holds (entity paths), on the ``sim_time`` timeline (robot time, s):

- ``world/scene/...``: the room's geometry (walls, objects, patches) once, static;
- ``world/robot/<body>``: every body of the Go2 with its 3D pose at each frame, its geoms (boxes,
  spheres, capsules, cylinders drawn as capsules) static underneath: the robot's model, moving;
- ``world/robot/base/head_camera``: the head RGB-D camera's frustum (a pinhole with its intrinsics) and,
  at ``camera_hz``, its colour and depth images;
- ``world/maps/semantic``, ``world/maps/cost``: after each navigate_to, the instance map as a textured
  quad lying on the floor where the map is, and the cost map (pale blue free, black costly) as one beside
  it, :data:`COST_MAP_GAP_M` east of the instance map (on top of it, it would hide it);
- ``world/paths/planned``, ``world/paths/walked``: the last plan's path and the walked trajectory;
- ``timeline/contact/<leg>``, ``timeline/base_height_m``: foot contacts (the gait's phase as it
  happens: 1 in stance, 0 in swing) and the base height, as scalars;
- ``timeline/skills``: a text log entry when each skill starts and ends, with its outcome;
- ``camera/overview``: the overview video frame (the MP4's picture), JPEG, at ``camera_hz``.

Rerun ``rerun-sdk >= 0.23`` (``rr.set_time(..., duration=)``, ``rr.Scalars``).
"""

from __future__ import annotations

from datetime import timedelta
from typing import Any

import mujoco
import numpy as np

LEGS = ("FL", "FR", "RL", "RR")
COST_MAP_GAP_M = 0.5        # between the instance map's east edge and the cost map's west edge
ROOM_MARGIN_M = 0.5         # the maps are shown over the room's bounds and this much around them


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
    """The viewer layout: the 3D world large on the left (the room and, east of it, where the cost map
    goes, seen from the south, 55 degrees down, where the viewer can set the eye); the overview video,
    the head camera and the timelines (contacts, base height, skills) on the right."""
    rrb = rr.blueprint
    eye: dict[str, Any] = {}
    if world is not None and hasattr(rrb, "EyeControls3D"):
        lo, hi = (np.asarray(b, float) for b in world.bounds)
        lo, hi = lo - ROOM_MARGIN_M, hi + ROOM_MARGIN_M          # the maps' extent
        hi = hi + [hi[0] - lo[0] + COST_MAP_GAP_M, 0.0]         # and the cost map's, beside it
        cx, cy = (lo + hi) / 2
        span = float(max(hi - lo))
        eye["eye_controls"] = rrb.EyeControls3D(position=[cx, cy - 0.65 * span, 0.95 * span],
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
        # rows batched into chunks over a second of wall time: one log call is one chunk otherwise
        # (~15,000 for the paper's example), which a viewer ingests a few at a time per frame
        if hasattr(rr, "ChunkBatcherConfig"):
            batching = rr.ChunkBatcherConfig(flush_tick=timedelta(seconds=1.0), flush_num_rows=4096,
                                             flush_num_bytes=4 << 20)
            rr.RecordingStream("quadrupedgpt", make_default=True, batcher_config=batching)
        else:                                                       # older rerun-sdk: its defaults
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

    def flush(self, timeout_s: float = 60.0) -> None:
        """Write out the rows still batched (up to a second of them) and wait until they are in the file."""
        recording = self.rr.get_data_recording()
        if recording is not None:
            recording.flush(timeout_sec=timeout_s)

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
        (r0, r1), (c0, c1) = _room_window(geo, self.world)
        corners_rc = np.array([[r0 - 0.5, c0 - 0.5], [r0 - 0.5, c1 - 0.5], [r1 - 0.5, c1 - 0.5], [r1 - 0.5, c0 - 0.5]])
        xy = geo.rc_to_world(corners_rc)
        uv = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]     # image row 0 is map row 0 (south)
        step = result.outcome.last_step
        window = (slice(r0, r1), slice(c0, c1))
        layers = {"semantic": (semantic_rgb(imap)[window], 0.0)}
        if step is not None and step.cost_map is not None:
            cost = np.nan_to_num(np.asarray(step.cost_map.cost, float), nan=1.0)[window]
            free = np.array([205.0, 225.0, 245.0])                  # pale blue free, black at cost 1
            image = (free * (1.0 - np.clip(cost, 0.0, 1.0))[..., None]).astype(np.uint8)
            layers["cost"] = (image, float(np.ptp(xy[:, 0])) + COST_MAP_GAP_M)
        for name, (image, dx) in layers.items():
            verts = np.column_stack([xy[:, 0] + dx, xy[:, 1], np.full(4, 0.005)])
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


def _room_window(geo: Any, world: Any, margin_m: float = ROOM_MARGIN_M) -> tuple[tuple[int, int], tuple[int, int]]:
    """The map's rows and columns ``((r0, r1), (c0, c1))`` (end exclusive) that cover the world's
    bounds plus ``margin_m``; the whole map without a world (the map reaches far past a room)."""
    m = geo.size_cells
    if world is None:
        return (0, m), (0, m)
    lo, hi = (np.asarray(b, float) for b in world.bounds)
    lo, hi = lo - margin_m, hi + margin_m
    rc = geo.world_to_rc(np.array([[lo[0], lo[1]], [lo[0], hi[1]], [hi[0], lo[1]], [hi[0], hi[1]]]))
    r0, c0 = (max(int(np.floor(v)), 0) for v in rc.min(axis=0))
    r1, c1 = (min(int(np.ceil(v)) + 1, m) for v in rc.max(axis=0))
    return ((r0, r1), (c0, c1)) if r1 > r0 and c1 > c0 else ((0, m), (0, m))
