"""Offscreen RGB-D + segmentation rendering of a named MuJoCo camera or a free pose.

Set ``MUJOCO_GL=egl`` (or ``osmesa``) before the first GL context is created for headless use.
Depth is metric z-depth along the optical axis (MuJoCo linearises its depth buffer between the near and
far planes). A :class:`~quadrupedgpt.robot.camera_model.DepthModel` (re-exported here) mimics an
Intel RealSense D435i: returns only in [min_m, max_m] (0.1-10 m by default, 0 elsewhere) and optional
seeded noise with the stereo error model sigma_z(z) = z^2 * subpixel / (f_px * baseline), f_px the focal
length in pixels of the sensor's native depth stream (385 px for the D435i at 640 x 480), whatever the
rendered image size.
"""

from __future__ import annotations

import mujoco
import numpy as np

from quadrupedgpt.errors import ConfigError, PerceptionError
from quadrupedgpt.perception.camera_pose import OPTICAL_TO_MUJOCO, check_pose
from quadrupedgpt.perception.frame import CameraIntrinsics, RGBDFrame
from quadrupedgpt.render import RenderError
from quadrupedgpt.robot.camera_model import DepthModel
from quadrupedgpt.world.build import FREE_CAMERA, LabelTable

__all__ = ["Camera", "DepthModel", "require_depth"]


class Camera:
    """Renders :class:`RGBDFrame` s from camera ``camera`` of ``model``; ``labels`` (from
    :meth:`World.label_table`) fills the frame's ``seg_ids`` with instance uids and its ``labels``.
    The GL context is made on the first render; call :meth:`close` (or use ``with``) to free it."""

    def __init__(self, model: mujoco.MjModel, labels: LabelTable | None = None, *, width: int = 320,
                 height: int = 240, camera: str = FREE_CAMERA, depth: DepthModel = DepthModel(),
                 seed: int = 0):
        cid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if cid < 0:
            names = [model.camera(i).name for i in range(model.ncam)]
            raise ConfigError(f"no camera {camera!r} in the model; cameras: {names}")
        if width <= 0 or height <= 0:
            raise ConfigError(f"image size must be positive, got {width} x {height}")
        if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
            raise ConfigError(f"{width} x {height} exceeds the model's offscreen buffer "
                              f"{model.vis.global_.offwidth} x {model.vis.global_.offheight}")
        if labels is not None and len(labels.geom_uid) != model.ngeom:
            raise ConfigError(f"label table has {len(labels.geom_uid)} geoms, the model {model.ngeom}: "
                              "build it with world.label_table(model) from this very model")
        self.model, self.labels, self.camera_id, self.depth_model = model, labels, cid, depth
        self.intrinsics = CameraIntrinsics.from_fov(width, height, float(model.cam_fovy[cid]))
        self._rng = np.random.default_rng(seed)
        self._renderer: mujoco.Renderer | None = None
        self._data: mujoco.MjData | None = None

    def _ensure(self) -> mujoco.Renderer:
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, self.intrinsics.height, self.intrinsics.width)
        return self._renderer

    def render(self, data: mujoco.MjData | None = None, *, cam_to_world: np.ndarray | None = None,
               time_s: float | None = None) -> RGBDFrame:
        """Render the camera as posed in ``data`` (its kinematics must be current, e.g. after
        ``mj_forward``), or at ``cam_to_world`` (4 x 4, optical convention) which overrides it.
        Without ``data`` a private ``MjData`` at the model's initial state is used."""
        if data is None:
            if self._data is None:
                self._data = mujoco.MjData(self.model)
                mujoco.mj_forward(self.model, self._data)
            data = self._data
        cid = self.camera_id
        if cam_to_world is not None:
            T = check_pose(cam_to_world)
            data.cam_xpos[cid] = T[:3, 3]
            data.cam_xmat[cid] = (T[:3, :3] @ OPTICAL_TO_MUJOCO).ravel()
        pose = np.eye(4)
        pose[:3, :3] = data.cam_xmat[cid].reshape(3, 3) @ OPTICAL_TO_MUJOCO
        pose[:3, 3] = data.cam_xpos[cid]
        r = self._ensure()
        r.update_scene(data, camera=cid)
        rgb = r.render().copy()
        r.enable_depth_rendering()
        r.update_scene(data, camera=cid)
        z = r.render().copy()
        r.disable_depth_rendering()
        seg_ids, labels = None, {}
        if self.labels is not None:
            seg = self._segmentation(r, data, cid)
            is_geom = (seg[..., 1] == mujoco.mjtObj.mjOBJ_GEOM) & (seg[..., 0] >= 0)
            seg_ids = np.where(is_geom, self.labels.geom_uid[np.clip(seg[..., 0], 0, None)], 0).astype(np.int32)
            labels = {int(u): self.labels.labels[int(u)] for u in np.unique(seg_ids) if u in self.labels.labels}
        depth = self.depth_model.apply(z, self._rng)
        t = float(data.time) if time_s is None else float(time_s)
        return RGBDFrame(rgb, depth, self.intrinsics, pose, t, seg_ids, labels)

    @staticmethod
    def _segmentation(r, data, cid: int, tries: int = 2) -> np.ndarray:
        """The (H, W, 2) segmentation image (object id, type). MuJoCo's renderer maps the GL read-back
        through a table and, seldom, under load, reads back an id past its end (IndexError): the frame
        is rendered again, and a second failure is a :class:`RenderError` (the walk ends camera_lost)."""
        for attempt in range(tries):
            r.enable_segmentation_rendering()
            try:
                r.update_scene(data, camera=cid)
                return r.render()
            except IndexError as exc:
                if attempt == tries - 1:
                    raise RenderError(f"the segmentation render returned ids outside the scene ({exc})") from None
            finally:
                r.disable_segmentation_rendering()
        raise AssertionError("unreachable")

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __enter__(self) -> Camera:  # noqa: PYI034
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def camera_mount(sim, camera_id: int) -> np.ndarray:
    """(4, 4) camera-to-base transform (optical convention) of a camera fixed on the base of ``sim``
    (a :class:`~quadrupedgpt.robot.sim.SimGo2`): a fixed fact of the robot's build, read from its model."""
    m = sim.model
    if m.cam_bodyid[camera_id] != sim.base_id:
        raise ConfigError(f"camera {m.camera(camera_id).name!r} is not fixed on the robot's base")
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, m.cam_quat[camera_id])
    T = np.eye(4)
    T[:3, :3] = R.reshape(3, 3) @ OPTICAL_TO_MUJOCO
    T[:3, 3] = m.cam_pos[camera_id]
    return T


def require_depth(frame: RGBDFrame) -> np.ndarray:
    """The frame's depth as float32 with NaN/inf/negative set to 0; :class:`PerceptionError` when no
    pixel has a valid return or the shape disagrees with the intrinsics."""
    d = np.asarray(frame.depth, dtype=np.float32)
    k = frame.intrinsics
    if d.shape != (k.height, k.width):
        raise PerceptionError(f"depth has shape {d.shape}, intrinsics say {(k.height, k.width)}")
    d = np.where(np.isfinite(d) & (d > 0), d, 0.0).astype(np.float32)
    if not np.any(d > 0):
        raise PerceptionError("depth image has no valid return (all zero, NaN or negative)")
    return d
