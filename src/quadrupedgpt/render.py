"""Offscreen rendering: RGB frames of a MuJoCo scene from a camera that follows a body, and MP4 videos.

The OpenGL backend is the one named by ``MUJOCO_GL`` (``egl``, ``osmesa``, ``glfw`` or ``cgl``); when it
is unset it defaults to ``egl`` on a Linux machine without a display (EGL renders without a GPU, through
Mesa's llvmpipe) and to ``glfw`` elsewhere (macOS, a desktop). The backend is chosen when a
:class:`Renderer` is made, so importing ``mujoco`` first does not matter.
"""

from __future__ import annotations

import importlib
import math
import os
import sys
import uuid
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING

import quadrupedgpt  # noqa: F401  (sets the headless default before mujoco is imported)

import mujoco
import numpy as np

from quadrupedgpt.errors import ConfigError, QuadrupedGPTError

if TYPE_CHECKING:
    from typing_extensions import Self

GL_BACKENDS = {"egl": "mujoco.egl", "osmesa": "mujoco.osmesa", "glfw": "mujoco.glfw", "cgl": "mujoco.cgl"}
_ADVICE = (
    "Set MUJOCO_GL=egl (headless, works without a GPU through Mesa: apt install libegl1 libgl1-mesa-dri),"
    " MUJOCO_GL=osmesa (apt install libosmesa6) or MUJOCO_GL=glfw (needs a display)."
)


class RenderError(QuadrupedGPTError):
    """Rendering cannot run: no usable OpenGL backend, or a bad frame or video request."""


def gl_backend() -> str:
    """The OpenGL backend to use: ``MUJOCO_GL`` in lower case; where it is unset or empty, ``egl`` on a
    Linux machine without a display, else ``glfw``."""
    headless = sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return os.environ.get("MUJOCO_GL", "").strip().lower() or ("egl" if headless else "glfw")


def make_gl_context(width: int, height: int):
    """Create and return an OpenGL context of the :func:`gl_backend`; RenderError with advice if none."""
    backend = gl_backend()
    if backend not in GL_BACKENDS:
        raise RenderError(
            f"MUJOCO_GL={backend!r} is not a rendering backend; allowed: {', '.join(GL_BACKENDS)}. {_ADVICE}"
        )
    try:
        module = importlib.import_module(GL_BACKENDS[backend])
        context = module.GLContext(width, height)
        context.make_current()
    except Exception as err:  # the backends fail with ImportError, OSError, RuntimeError or GL errors
        raise RenderError(
            f"cannot create an OpenGL context with MUJOCO_GL={backend!r}: {err}. {_ADVICE}"
        ) from err
    return context


@dataclass(frozen=True)
class TrackingCamera:
    """A camera at ``distance_m`` from a body, looking at it from ``azimuth_deg`` and ``elevation_deg``.

    MuJoCo's free-camera angles: the camera looks along azimuth (degrees from +x towards +y), tilted
    down by ``-elevation_deg``. The default, 30 degrees, views a robot walking along +x from behind its
    right side. With ``follow_yaw`` the azimuth is relative to the body's heading instead of +x.
    With ``body=None`` the camera looks at the fixed point ``lookat``.
    """

    body: str | None = "base"
    distance_m: float = 2.0
    azimuth_deg: float = 30.0
    elevation_deg: float = -20.0
    follow_yaw: bool = False
    lookat: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.distance_m) and self.distance_m > 0.0):
            raise ConfigError(f"TrackingCamera.distance_m must be positive, got {self.distance_m!r}")
        if not -90.0 <= self.elevation_deg <= 90.0:
            raise ConfigError(
                f"TrackingCamera.elevation_deg must be in [-90, 90], got {self.elevation_deg!r}"
            )


class Renderer:
    """Renders RGB frames of ``data`` offscreen, from a :class:`TrackingCamera` or a camera of the model.

    Use as a context manager (or call :meth:`close`) to free the OpenGL context. If the model's
    offscreen framebuffer (``model.vis.global_.offwidth/offheight``) is smaller than the image, it is
    enlarged.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        width: int = 640,
        height: int = 480,
        camera: TrackingCamera | str = TrackingCamera(),
    ) -> None:
        if not (
            isinstance(width, int) and isinstance(height, int) and 0 < width <= 4096 and 0 < height <= 4096
        ):
            raise ConfigError(f"image size must be whole pixels in 1..4096, got {width!r} x {height!r}")
        self.model, self.data, self.width, self.height = model, data, width, height
        self._camera = mujoco.MjvCamera()
        self._tracking = camera if isinstance(camera, TrackingCamera) else None
        self._body_id = -1
        if isinstance(camera, str):
            cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
            if cam_id < 0:
                names = [model.camera(i).name for i in range(model.ncam)]
                raise ConfigError(f"no camera named {camera!r} in the model; allowed: {names}")
            self._camera.type, self._camera.fixedcamid = mujoco.mjtCamera.mjCAMERA_FIXED, cam_id
        elif camera.body is not None:
            self._body_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, camera.body)
            if self._body_id < 0:
                names = [model.body(i).name for i in range(model.nbody)][:20]
                raise ConfigError(f"no body named {camera.body!r} to track; bodies include: {names}")
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        self._gl = make_gl_context(width, height)
        self._scene = mujoco.MjvScene(model, maxgeom=10000)
        self._option = mujoco.MjvOption()
        try:  # a context without a GL platform behind it (e.g. glfw with no display) fails here
            self._context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        except Exception as err:
            self._gl.free()
            raise RenderError(
                f"MuJoCo cannot render with MUJOCO_GL={gl_backend()!r}: {err}. {_ADVICE}"
            ) from err
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._context)
        self._viewport = mujoco.MjrRect(0, 0, width, height)

    def _aim(self) -> None:
        cam, track = self._camera, self._tracking
        if track is None:
            return
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.distance, cam.elevation, cam.azimuth = track.distance_m, track.elevation_deg, track.azimuth_deg
        if self._body_id < 0:
            cam.lookat[:] = track.lookat
            return
        cam.lookat[:] = self.data.xpos[self._body_id]
        if track.follow_yaw:
            xmat = self.data.xmat[self._body_id]
            cam.azimuth += math.degrees(math.atan2(xmat[3], xmat[0]))

    def frame(self) -> np.ndarray:
        """The current view of ``data`` as an (height, width, 3) uint8 RGB image, top row first."""
        if self._context is None:
            raise RenderError("this Renderer is closed")
        self._gl.make_current()
        self._aim()
        mujoco.mjv_updateScene(
            self.model, self.data, self._option, None, self._camera, mujoco.mjtCatBit.mjCAT_ALL, self._scene
        )
        mujoco.mjr_render(self._viewport, self._scene, self._context)
        rgb = np.empty((self.height, self.width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(rgb, None, self._viewport, self._context)
        return np.flipud(rgb).copy()

    def close(self) -> None:
        """Free the MuJoCo render context and the OpenGL context (safe to call twice)."""
        if self._context is not None:
            self._gl.make_current()
            self._context.free()
            self._context = None
            self._gl.free()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class VideoWriter:
    """Writes RGB frames to an MP4 (H.264) file; the file appears only when the ``with`` block succeeds.

    Frames go to a hidden temporary file beside ``path``, renamed to ``path`` on a clean exit or an
    interruption (Ctrl-C: the video of what was done is kept) and deleted on any other exception, so
    a crash never leaves a half-written video. Odd frame sizes are padded by one pixel (H.264 needs
    even sizes).
    """

    def __init__(self, path: str | os.PathLike[str], fps: float = 30.0) -> None:
        self.path = Path(path)
        if self.path.suffix.lower() != ".mp4":
            raise ConfigError(f"video path must end in .mp4, got {str(self.path)!r}")
        if not (math.isfinite(fps) and 0.0 < fps <= 240.0):
            raise ConfigError(f"fps must be in (0, 240], got {fps!r}")
        self.fps = float(fps)
        self.frames = 0
        self._shape: tuple[int, ...] | None = None
        self._writer = None
        self._tmp = self.path.with_name(f".{self.path.stem}.{uuid.uuid4().hex[:8]}.partial.mp4")

    def __enter__(self) -> Self:
        import imageio.v2 as imageio

        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._writer = imageio.get_writer(
                self._tmp,
                format="FFMPEG",
                fps=self.fps,
                codec="libx264",
                quality=7,
                macro_block_size=1,
                ffmpeg_log_level="error",
            )
        except OSError as exc:
            raise RenderError(f"cannot write the video {str(self.path)!r}: {exc.strerror or exc}") from None
        return self

    def append(self, frame: np.ndarray) -> None:
        """Add one (H, W, 3) uint8 RGB frame; every frame must have the size of the first."""
        if self._writer is None:
            raise RenderError("VideoWriter.append called outside its `with` block")
        frame = np.asarray(frame)
        if frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] != 3:
            raise RenderError(
                f"a video frame must be an (H, W, 3) uint8 array, got {frame.shape} {frame.dtype}"
            )
        if self._shape is not None and frame.shape != self._shape:
            raise RenderError(f"frame size {frame.shape} differs from the first frame's {self._shape}")
        self._shape = frame.shape
        pad = ((0, frame.shape[0] % 2), (0, frame.shape[1] % 2), (0, 0))
        self._writer.append_data(np.pad(frame, pad, mode="edge"))
        self.frames += 1

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        writer, self._writer = self._writer, None
        closed = False
        try:
            if writer is not None:
                writer.close()
            closed = True
        finally:
            keep = exc_type is None or issubclass(exc_type, KeyboardInterrupt)
            if closed and keep and self.frames > 0:
                os.replace(self._tmp, self.path)
            else:
                self._tmp.unlink(missing_ok=True)
        if exc_type is None and self.frames == 0:
            raise RenderError(f"no frames were written to {str(self.path)!r}; no video was made")
