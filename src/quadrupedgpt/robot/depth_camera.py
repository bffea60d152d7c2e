"""The Go2's mapping depth camera: a D435i on a bracket on top of the head, pitched down at the ground.

Mount (:class:`DepthCameraConfig`): optical centre at ``pos_base_m`` = (0.33, 0, 0.10) in the base
frame, over the front edge of the head (the official model's head reaches x = 0.332 m and z = 0.08 m
there; a camera lower or further back has the head in its lower rays), looking along the base's x axis
pitched ``pitch_down_rad`` = 0.70 (40 deg) down. At the walking height (base 0.30 m above flat ground,
camera 0.40 m) the 58 deg vertical field of view spans rays from 11 to 69 deg below the horizon: they
meet flat ground from 0.48 m ahead of the base (just ahead of the front feet, whose footholds land up
to about 0.35 m ahead at 1 m/s; the ground under them was seen a few frames before) to 2.3 m ahead,
inside the 3 m the D435i is used to for mapping. A steeper pitch shortens the far reach (0.3 m less
per 2 deg); a shallower one puts the upper rows beyond range for little gain. With this mount no
robot pixel was in view in 250 frames each of walking on four terrains (the project's model), nor
standing (both models); a foot swinging far forward on a slope did enter the lower rows of a lower
mount, so the mapper cuts the legs out of each frame (:mod:`quadrupedgpt.estimation.depth_points`).

Mount transform (:func:`mount_transform`): camera-to-base, optical convention (x right, y down,
z forward): forward f = (cos p, 0, -sin p), right r = (0, -1, 0), down d = f x r = (-sin p, 0, -cos p);
``T_base_cam = [[r d f pos]]``. The map is fused with ``T_world_cam = T_world_base(estimated) @
T_base_cam``; the render itself is posed by the simulator (it is the physical camera).

:class:`DepthCamera` renders depth only (no colour, no segmentation) with ``mujoco.Renderer`` at
``width x height`` and applies the config's :class:`~quadrupedgpt.robot.camera_model.DepthModel`
(D435i for mapping: 0.2-3 m, stereo noise, 2 % random holes, holes at 70 % of the edge pixels, no
return where the true depth is out of range).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import mujoco
import numpy as np

from quadrupedgpt.errors import ConfigError, RobotError
from quadrupedgpt.robot.camera_model import OPTICAL_TO_MUJOCO, CameraIntrinsics, DepthModel

D435I_MAPPING = DepthModel(min_m=0.2, max_m=3.0, noise=True, dropout=0.02, edge_dropout=0.7,
                           edge_disparity_px=1.0, true_range_only=True)


@dataclass(frozen=True)
class DepthCameraConfig:
    """Where the depth camera sits on the base and what it delivers.

    ``pos_base_m``: optical centre in the base frame (m); ``pitch_down_rad``: optical axis below the
    base's x axis; ``fovy_deg``: vertical field of view (the D435i's depth stream: 58 deg); ``width``,
    ``height``: rendered image size (px); ``depth``: range, noise and holes.
    """

    name: str = "depth_cam"
    body: str = "base"
    pos_base_m: tuple[float, float, float] = (0.33, 0.0, 0.10)
    pitch_down_rad: float = 0.70
    fovy_deg: float = 58.0
    width: int = 64
    height: int = 48
    depth: DepthModel = field(default_factory=lambda: D435I_MAPPING)

    def __post_init__(self) -> None:
        if not (isinstance(self.width, int) and isinstance(self.height, int) and self.width > 2
                and self.height > 2):
            raise ConfigError(f"depth image size must be whole pixels > 2, got {self.width} x {self.height}")
        if not 1.0 < self.fovy_deg < 170.0:
            raise ConfigError(f"fovy_deg must lie in (1, 170), got {self.fovy_deg}")
        if not -np.pi / 2 <= self.pitch_down_rad <= np.pi / 2:
            raise ConfigError(f"pitch_down_rad must lie in [-pi/2, pi/2], got {self.pitch_down_rad}")
        if len(self.pos_base_m) != 3 or not np.all(np.isfinite(self.pos_base_m)):
            raise ConfigError(f"pos_base_m must be 3 finite numbers, got {self.pos_base_m!r}")

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return CameraIntrinsics.from_fov(self.width, self.height, self.fovy_deg)


def mount_transform(config: DepthCameraConfig = DepthCameraConfig()) -> np.ndarray:
    """(4, 4) camera-to-base transform, optical convention (x right, y down, z forward)."""
    p = config.pitch_down_rad
    T = np.eye(4)
    T[:3, 0] = (0.0, -1.0, 0.0)
    T[:3, 1] = (-np.sin(p), 0.0, -np.cos(p))
    T[:3, 2] = (np.cos(p), 0.0, -np.sin(p))
    T[:3, 3] = config.pos_base_m
    return T


def add_depth_camera(spec: mujoco.MjSpec, config: DepthCameraConfig = DepthCameraConfig()) -> None:
    """Add the camera to ``config.body`` of ``spec`` (MuJoCo axes: x = optical x, y = -optical y)."""
    body = spec.body(config.body)
    if body is None:
        raise RobotError(f"the model has no body {config.body!r} to mount the depth camera on")
    R = mount_transform(config)[:3, :3] @ OPTICAL_TO_MUJOCO
    body.add_camera(name=config.name, pos=list(config.pos_base_m),
                    xyaxes=[*R[:, 0], *R[:, 1]], fovy=config.fovy_deg)


class DepthCamera:
    """Renders the mounted camera's depth (H, W) float32 m along the optical axis, 0 = no return.

    ``seed`` (an int or a ``numpy.random.Generator``) drives the noise and holes. The GL context is
    made on the first render; call :meth:`close` (or use ``with``)."""

    def __init__(self, model: mujoco.MjModel, config: DepthCameraConfig = DepthCameraConfig(),
                 seed: int | np.random.Generator = 0):
        cid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, config.name)
        if cid < 0:
            raise ConfigError(f"no camera {config.name!r} in the model; build it with "
                              "robot.sim.build_model (which mounts it) or add_depth_camera")
        if config.width > model.vis.global_.offwidth or config.height > model.vis.global_.offheight:
            raise ConfigError(f"{config.width} x {config.height} exceeds the model's offscreen buffer "
                              f"{model.vis.global_.offwidth} x {model.vis.global_.offheight}")
        if abs(float(model.cam_fovy[cid]) - config.fovy_deg) > 1e-6:
            raise ConfigError(f"camera {config.name!r} has fovy {model.cam_fovy[cid]} deg, the config "
                              f"{config.fovy_deg}: use the config the model was built with")
        self.model, self.config, self.camera_id = model, config, cid
        self.intrinsics = config.intrinsics
        self._rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        self._renderer: _DepthRenderer | None = None
        self._scratch = mujoco.MjData(model)

    def _sync(self, data: mujoco.MjData) -> mujoco.MjData:
        """A private copy of ``data``'s positions with current kinematics: after ``mj_step`` the
        simulator's frames lag ``qpos`` by one step, and its ``MjData`` must stay untouched."""
        s = self._scratch
        s.qpos[:] = data.qpos
        s.mocap_pos[:] = data.mocap_pos
        s.mocap_quat[:] = data.mocap_quat
        s.time = data.time
        mujoco.mj_kinematics(self.model, s)
        mujoco.mj_camlight(self.model, s)
        return s

    def pose(self, data: mujoco.MjData) -> np.ndarray:
        """(4, 4) camera-to-world of the physical camera at ``data.qpos`` (simulator truth)."""
        s = self._sync(data)
        T = np.eye(4)
        T[:3, :3] = s.cam_xmat[self.camera_id].reshape(3, 3) @ OPTICAL_TO_MUJOCO
        T[:3, 3] = s.cam_xpos[self.camera_id]
        return T

    def render_true(self, data: mujoco.MjData) -> np.ndarray:
        """Noise-free depth (m) at ``data.qpos`` as MuJoCo renders it (far plane where nothing is hit)."""
        if self._renderer is None:
            self._renderer = _DepthRenderer(self.model, self.camera_id, self.config.width, self.config.height)
        return self._renderer.render(self._sync(data))

    def render(self, data: mujoco.MjData) -> np.ndarray:
        """The sensor's depth (m, 0 = no return) at ``data.qpos``: the true depth through the depth
        model (range, noise, random and edge holes). ``data`` itself is not modified."""
        return self.config.depth.apply(self.render_true(data), self._rng)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __enter__(self) -> DepthCamera:  # noqa: PYI034
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


_SHARED_GL: dict[str, object] = {}


def _shared_gl_context() -> object:
    """One offscreen OpenGL context per process, made current, for every depth camera: making a
    context costs about as much as 500 control steps (0.4 s here), a model's render context on an
    existing one a sixth of that, and an episode makes one depth camera."""
    ctx = _SHARED_GL.get("ctx") if _SHARED_GL.get("pid") == os.getpid() else None   # not a forked parent's
    if ctx is None:
        from mujoco import gl_context

        if gl_context.GLContext is None:
            raise RobotError("no OpenGL backend for the depth camera: set MUJOCO_GL=egl (headless, CPU) "
                             "or osmesa")
        ctx = _SHARED_GL["ctx"] = gl_context.GLContext(64, 64)
        _SHARED_GL["pid"] = os.getpid()
    ctx.make_current()
    return ctx


class _DepthRenderer:
    """Metric depth of one fixed camera of ``model``, rendered offscreen on the shared context
    (MuJoCo's ``Renderer`` with its own context per instance, minus that context)."""

    def __init__(self, model: mujoco.MjModel, camera_id: int, width: int, height: int):
        _shared_gl_context()
        self.model, self.width, self.height = model, width, height
        self._scene = mujoco.MjvScene(model=model, maxgeom=max(1000, 2 * model.ngeom))
        self._option = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._camera.fixedcamid = camera_id
        glob = model.vis.global_
        size = glob.offwidth, glob.offheight
        glob.offwidth, glob.offheight = width, height        # an offscreen buffer of the image's size
        try:
            self._con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_50)
        finally:
            glob.offwidth, glob.offheight = size
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
        self._con.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        self._rect = mujoco.MjrRect(0, 0, width, height)
        extent = model.stat.extent
        near, far = np.float32(model.vis.map.znear * extent), np.float32(model.vis.map.zfar * extent)
        c = -(far + near) / (far - near)
        d = -(np.float32(2) * far * near) / (far - near)
        self._c, self._d = np.float32(-0.5) * c - np.float32(0.5), np.float32(-0.5) * d

    def render(self, data: mujoco.MjData) -> np.ndarray:
        """(H, W) float32 z-depth (m) along the optical axis, rows top to bottom."""
        _shared_gl_context()
        mujoco.mjv_updateScene(self.model, data, self._option, None, self._camera,
                               mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = True      # no lighting or textures needed
        self._scene.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = True
        mujoco.mjr_render(self._rect, self._scene, self._con)
        buf = np.empty((self.height, self.width), dtype=np.float32)
        mujoco.mjr_readPixels(None, buf, self._rect, self._con)
        depth = (self._d / (buf.astype(np.float64) + self._c)).astype(np.float32)
        return np.flipud(depth).copy()

    def close(self) -> None:
        if self._con is not None:
            _shared_gl_context()
            self._con.free()
            self._con = None
