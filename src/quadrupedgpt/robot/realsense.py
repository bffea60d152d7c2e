"""An Intel RealSense D435i as the RGB-D camera: depth aligned to colour, as :class:`RGBDFrame` objects.

``pyrealsense2`` (the ``[go2]`` extra; on Linux it also needs ``libusb-1.0``) is imported only when a
camera is opened. Depth is aligned to the colour stream (``rs.align(rs.stream.color)``), so both
images share the colour camera's intrinsics, which :func:`intrinsics_from_rs` turns into a
:class:`~quadrupedgpt.robot.camera_model.CameraIntrinsics`. RealSense pixel coordinates put (0, 0) at the
centre of the top-left pixel and its optical frame is x right, y down, z forward — the same conventions
as :mod:`quadrupedgpt.perception.projection`, so no conversion is needed. The D435i's colour stream
reports (near-)zero distortion; a model with large coefficients gets a warning (the project's pinhole
model ignores distortion).
"""

from __future__ import annotations

import importlib
import logging
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from quadrupedgpt.errors import PerceptionError
from quadrupedgpt.perception.frame import RGBDFrame
from quadrupedgpt.robot.camera_model import CameraIntrinsics

if TYPE_CHECKING:
    from typing_extensions import Self

log = logging.getLogger(__name__)
INSTALL_HELP = ("pyrealsense2 is not installed: pip install 'quadrupedgpt[go2]' (Linux also needs the "
                "system library libusb-1.0, e.g. apt install libusb-1.0-0)")


def load_realsense() -> Any:
    """Import ``pyrealsense2``; PerceptionError with install advice when it is missing."""
    try:
        return importlib.import_module("pyrealsense2")
    except ImportError as err:
        raise PerceptionError(f"{INSTALL_HELP} ({err})") from err


def intrinsics_from_rs(intr: Any, max_distortion: float = 1e-3) -> CameraIntrinsics:
    """A ``pyrealsense2.intrinsics`` as :class:`CameraIntrinsics` (width, height, fx, fy, ppx, ppy)."""
    coeffs = np.asarray(list(getattr(intr, "coeffs", [0.0] * 5)), dtype=float)
    if np.abs(coeffs).max(initial=0.0) > max_distortion:
        log.warning("RealSense stream has distortion coefficients %s; the pinhole model ignores them",
                    np.round(coeffs, 4).tolist())
    return CameraIntrinsics(int(intr.width), int(intr.height), float(intr.fx), float(intr.fy),
                            float(intr.ppx), float(intr.ppy))


def frame_from_arrays(color: np.ndarray, depth_raw: np.ndarray, depth_scale_m: float,
                      intrinsics: CameraIntrinsics, cam_to_world: np.ndarray, time_s: float = 0.0) -> RGBDFrame:
    """An :class:`RGBDFrame` from a colour image (H, W, 3) uint8 RGB and aligned raw depth (H, W)
    uint16 (units of ``depth_scale_m`` metres; 0 = no return)."""
    color = np.asarray(color)
    depth_raw = np.asarray(depth_raw)
    shape = (intrinsics.height, intrinsics.width)
    if color.shape != (*shape, 3) or color.dtype != np.uint8:
        raise PerceptionError(f"colour must be {shape[0]}x{shape[1]}x3 uint8, got {color.shape} {color.dtype}")
    if depth_raw.shape != shape:
        raise PerceptionError(f"aligned depth must be {shape[0]}x{shape[1]}, got {depth_raw.shape}")
    if not depth_scale_m > 0:
        raise PerceptionError(f"depth scale must be positive, got {depth_scale_m}")
    depth = depth_raw.astype(np.float32) * np.float32(depth_scale_m)
    return RGBDFrame(rgb=color.copy(), depth=depth, intrinsics=intrinsics,
                     cam_to_world=np.asarray(cam_to_world, dtype=float), time_s=float(time_s))


@dataclass(frozen=True)
class RealSenseConfig:
    """Stream settings: colour and depth at the same size and rate; ``serial`` picks one camera."""

    width: int = 640
    height: int = 480
    fps: int = 30
    serial: str | None = None
    timeout_ms: int = 2000


class RealSenseCamera:
    """Streams aligned RGB-D frames. ``open()`` starts the pipeline; use as a context manager."""

    def __init__(self, config: RealSenseConfig = RealSenseConfig()):
        self.config = config
        self._rs: Any = None
        self._pipeline: Any = None
        self._align: Any = None
        self.depth_scale_m = 0.0
        self.intrinsics: CameraIntrinsics | None = None

    def open(self) -> RealSenseCamera:
        rs = self._rs = load_realsense()
        c = self.config
        cfg = rs.config()
        if c.serial:
            cfg.enable_device(c.serial)
        cfg.enable_stream(rs.stream.depth, c.width, c.height, rs.format.z16, c.fps)
        cfg.enable_stream(rs.stream.color, c.width, c.height, rs.format.rgb8, c.fps)
        self._pipeline = rs.pipeline()
        try:
            profile = self._pipeline.start(cfg)
        except RuntimeError as err:
            raise PerceptionError(f"cannot start the RealSense ({err}); is a D435i plugged in over USB 3?") from err
        self.depth_scale_m = float(profile.get_device().first_depth_sensor().get_depth_scale())
        color_profile = profile.get_stream(rs.stream.color).as_video_stream_profile()
        self.intrinsics = intrinsics_from_rs(color_profile.get_intrinsics())
        self._align = rs.align(rs.stream.color)
        return self

    def read(self, cam_to_world: np.ndarray) -> RGBDFrame:
        """The next aligned frame, posed at ``cam_to_world`` (4 x 4, optical frame)."""
        if self._pipeline is None or self.intrinsics is None:
            raise PerceptionError("RealSenseCamera.read() before open()")
        try:
            frames = self._align.process(self._pipeline.wait_for_frames(self.config.timeout_ms))
        except RuntimeError as err:
            raise PerceptionError(f"no RealSense frame within {self.config.timeout_ms} ms ({err})") from err
        depth, color = frames.get_depth_frame(), frames.get_color_frame()
        if not depth or not color:
            raise PerceptionError("RealSense delivered a frame set without depth or colour")
        return frame_from_arrays(np.asanyarray(color.get_data()), np.asanyarray(depth.get_data()),
                                 self.depth_scale_m, self.intrinsics, cam_to_world,
                                 float(frames.get_timestamp()) / 1000.0)

    def close(self) -> None:
        if self._pipeline is not None:
            self._pipeline.stop()
            self._pipeline = None

    def __enter__(self) -> Self:
        return self.open()

    def __exit__(self, *exc: object) -> None:
        self.close()
