"""A running simulation for the agent: a world with the Go2 at its start marker, the skill runner,
navigate_to from the navigation layer, and what watches it (MP4 video, ``mujoco.viewer``, a Rerun
recording: :mod:`quadrupedgpt.agent.rerun`).

``with SimSession(SessionConfig(...)) as s: Agent(reasoner, s.runner).execute(...)``; navigate_to is
added by :func:`quadrupedgpt.agent.navigation.attach_navigation`.
Frames are taken at ``video_fps`` of robot time from the runner's ``on_step`` callback, so the
video shows every motion, walking included, at real speed.
"""

from __future__ import annotations

import logging
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any

import numpy as np

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.estimation.senses import SensingConfig
from quadrupedgpt.navigation.session import world_senses, world_sim
from quadrupedgpt.robot.sim import SimGo2
from quadrupedgpt.skills.sim_runner import SimSkillConfig, SimSkillRunner
from quadrupedgpt.skills.speech import default_speaker
from quadrupedgpt.world.build import World
from quadrupedgpt.world.scenarios import make_world

if TYPE_CHECKING:
    from typing_extensions import Self

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SessionConfig:
    """Which world, and what records the run (paths may be None: nothing written)."""

    world: str = "bed_grass_clothes"
    seed: int = 0
    video: Path | None = None
    video_fps: float = 25.0
    video_size: tuple[int, int] = (640, 480)
    viewer: bool = False
    rerun: Path | None = None
    speech_dir: Path | None = None
    # what the robot's controllers read: the elevation map from its depth camera and the estimated state
    sensing: SensingConfig = field(default_factory=SensingConfig)


def overview_camera(world: World, aspect: float) -> Any:
    """A fixed camera that sees the whole world from the south, 60 degrees down (``aspect``: w / h)."""
    from quadrupedgpt.render import TrackingCamera

    lo, hi = world.bounds
    cx, cy = (lo + hi) / 2
    sx, sy = hi - lo
    return TrackingCamera(body=None, lookat=(float(cx), float(cy), 0.0),
                          distance_m=float(1.05 * max(sx / aspect * 1.33, sy * 1.33)) + 0.5,
                          azimuth_deg=90.0, elevation_deg=-60.0)


def has_display() -> bool:
    """Whether a window can open (an X11 or Wayland display on Linux; assumed elsewhere)."""
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


def import_rerun() -> Any:
    """The ``rerun`` module, or ConfigError with how to install it."""
    try:
        import rerun
    except ImportError:
        raise ConfigError("--rerun needs the optional rerun-sdk: pip install rerun-sdk "
                          "(or pip install 'quadrupedgpt[rerun]'); run without --rerun otherwise") from None
    return rerun


class SimSession:
    """The simulated Go2 in a named world (or ``world``), with its skill runner (see the module docstring)."""

    def __init__(self, config: SessionConfig, world: World | None = None) -> None:
        if config.viewer and not has_display():
            raise ConfigError("--viewer needs a display (DISPLAY or WAYLAND_DISPLAY is not set); "
                              "use --video out.mp4 on a headless machine")
        self.rr = import_rerun() if config.rerun is not None else None
        self.config = config
        self.world = world if world is not None else make_world(config.world, config.seed)
        self.sim = world_sim(self.world)
        speaker = default_speaker(config.speech_dir)
        self.runner = SimSkillRunner(self.sim, SimSkillConfig(callback_hz=config.video_fps), speaker=speaker,
                                     on_step=self._on_step,
                                     senses=world_senses(self.sim, self.world, config.sensing, config.seed))
        self.navigation: Any = None      # the run's map (navigation.RunMap) once navigate_to is attached
        self.recorder: Any = None        # the Rerun recorder (agent.rerun.RerunRecorder), when recording
        self._writer: Any = None
        self._renderer: Any = None
        self._inset: Any = None
        self._viewer: Any = None
        self.frames = 0

    # -- watching --------------------------------------------------------------------------------
    def __enter__(self) -> Self:
        from quadrupedgpt.render import Renderer, TrackingCamera, VideoWriter

        if self.config.video is not None or self.rr is not None:
            w, h = self.config.video_size
            self._renderer = Renderer(self.sim.model, self.sim.data, width=w, height=h,
                                      camera=overview_camera(self.world, w / h))
            side = TrackingCamera(distance_m=2.2, azimuth_deg=90.0, elevation_deg=-20.0, follow_yaw=True)
            self._inset = Renderer(self.sim.model, self.sim.data, width=w // 4 * 2, height=h, camera=side)
        if self.config.video is not None:
            self._writer = VideoWriter(self.config.video, fps=self.config.video_fps).__enter__()
        if self.config.viewer:
            import mujoco.viewer

            self._viewer = mujoco.viewer.launch_passive(self.sim.model, self.sim.data)
        if self.rr is not None:
            from quadrupedgpt.agent.rerun import RerunRecorder

            self.recorder = RerunRecorder(self.rr, self.sim, self.world, str(self.config.rerun))
            self.recorder.start()
        self._on_step(self.sim)
        return self

    def frame(self) -> np.ndarray:
        """The room from above (left) beside a side view that follows the robot (right)."""
        frame = np.concatenate([self._renderer.frame(), self._inset.frame()], axis=1)
        frame[:, self._renderer.width - 1:self._renderer.width + 1] = 255
        return frame

    def _on_step(self, sim: SimGo2) -> None:
        wanted = self._writer is not None or (self.recorder is not None and self.recorder.wants_frame())
        frame = self.frame() if self._renderer is not None and wanted else None
        if self._writer is not None and frame is not None:
            self._writer.append(frame)
        if self._viewer is not None and self._viewer.is_running():
            self._viewer.sync()
        if self.rr is not None:
            self._log_rerun(sim, frame)
        self.frames += 1

    def _log_rerun(self, sim: SimGo2, frame: np.ndarray | None) -> None:
        if self.recorder is not None:
            self.recorder.on_step(frame)

    def on_trace_event(self, event: dict[str, Any]) -> None:
        """A trace listener: skills and navigation results into the Rerun recording."""
        if self.recorder is not None:
            self.recorder.on_event(event, self.navigation)

    def log_image(self, path: str, image: np.ndarray) -> None:
        """An extra image in the Rerun recording (the final maps), when recording."""
        if self.rr is not None:
            self.rr.log(path, self.rr.Image(image))

    def hold(self, seconds: float) -> None:
        """Keep the last posture for ``seconds`` (the video's closing frames)."""
        self.runner.hold(seconds)

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if self._writer is not None:
            writer, self._writer = self._writer, None
            writer.__exit__(exc_type, exc, tb)
        if self._renderer is not None:
            self._renderer.close()
            self._inset.close()
            self._renderer = self._inset = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
