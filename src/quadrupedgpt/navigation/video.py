"""A chase-camera video of a navigation run: frames from ``runner.on_step`` at ``fps``, an MP4 by imageio."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from quadrupedgpt.robot.sim import SimGo2


class ChaseRecorder:
    """Call as ``runner.on_step``; :meth:`save` writes the MP4. Frames: a camera tracking the base from
    behind and above, ``width`` x ``height`` pixels."""

    def __init__(self, sim: SimGo2, fps: float = 10.0, callback_hz: float = 50.0, width: int = 480,
                 height: int = 360, distance_m: float = 3.0, elevation_deg: float = -55.0) -> None:
        self.renderer = mujoco.Renderer(sim.model, height, width)
        self.cam = mujoco.MjvCamera()
        self.cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self.cam.trackbodyid = sim.base_id
        self.cam.distance, self.cam.elevation = distance_m, elevation_deg
        self.every = max(1, round(callback_hz / fps))
        self.fps = fps
        self.frames: list[np.ndarray] = []
        self._n = 0

    def __call__(self, sim: SimGo2) -> None:
        self._n += 1
        if self._n % self.every:
            return
        yaw = float(np.degrees(np.arctan2(sim.data.xmat[sim.base_id][3], sim.data.xmat[sim.base_id][0])))
        self.cam.azimuth = yaw
        self.renderer.update_scene(sim.data, self.cam)
        self.frames.append(self.renderer.render().copy())

    def save(self, path: str | Path) -> Path:
        import imageio.v2 as imageio

        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        imageio.mimsave(out, self.frames, fps=self.fps, macro_block_size=8)
        return out

    def close(self) -> None:
        self.renderer.close()
