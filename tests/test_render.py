"""Offscreen frames of a terrain scene, a camera that follows its body, and MP4 files read back."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings

import imageio.v2 as imageio
import mujoco
import numpy as np
import pytest

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.render import Renderer, RenderError, TrackingCamera, VideoWriter, make_gl_context
from quadrupedgpt.terrain import get_terrain


@pytest.fixture(scope="module")
def scene() -> tuple[mujoco.MjModel, mujoco.MjData]:
    try:
        make_gl_context(8, 8).free()
    except RenderError as err:
        pytest.skip(f"no OpenGL backend on this machine: {err}")
    terrain = get_terrain("upward_stairs")
    spec = mujoco.MjSpec()
    terrain.add_to_spec(spec)
    base = spec.worldbody.add_body(name="base", pos=[0.0, 0.0, terrain.start_height + 0.3])
    base.add_freejoint()
    base.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.2, 0.1, 0.06], rgba=[1, 0, 0, 1])
    spec.worldbody.add_camera(name="overhead", pos=[0, 0, 8], xyaxes=[1, 0, 0, 0, 1, 0])
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def _red_centroid(rgb: np.ndarray) -> np.ndarray:
    r, g, b = (rgb[..., i].astype(int) for i in range(3))
    rows, cols = np.nonzero((r > 120) & (g < 60) & (b < 60))
    assert len(rows) > 20, "the red box is not in view"
    return np.array([rows.mean() / rgb.shape[0], cols.mean() / rgb.shape[1]])


def test_frame_shows_the_scene_and_follows_the_body(scene):
    model, data = scene
    with Renderer(model, data, width=160, height=120) as renderer:
        rgb = renderer.frame()
        assert rgb.shape == (120, 160, 3) and rgb.dtype == np.uint8
        assert rgb.std() > 10  # not blank: sky, checker and the box
        np.testing.assert_allclose(_red_centroid(rgb), [0.5, 0.5], atol=0.12)
        data.qpos[:3] = [3.0, -2.0, 0.5]  # out on the stairs
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(_red_centroid(renderer.frame()), [0.5, 0.5], atol=0.12)
        top = renderer.frame()[:10].astype(float)
        assert top[..., 2].mean() > top[..., 0].mean()  # the sky is at the top: the image is upright
    data.qpos[:3] = [0.0, 0.0, 0.0]


def test_named_camera_and_closed_renderer(scene):
    model, data = scene
    renderer = Renderer(model, data, width=64, height=48, camera="overhead")
    assert renderer.frame().std() > 5
    renderer.close()
    renderer.close()
    with pytest.raises(RenderError, match="closed"):
        renderer.frame()


def test_bad_requests_are_clear_errors(scene, monkeypatch):
    model, data = scene
    with pytest.raises(ConfigError, match="no body named 'torso'"):
        Renderer(model, data, camera=TrackingCamera(body="torso"))
    with pytest.raises(ConfigError, match="no camera named 'nose'"):
        Renderer(model, data, camera="nose")
    with pytest.raises(ConfigError, match="distance_m"):
        TrackingCamera(distance_m=0.0)
    monkeypatch.setenv("MUJOCO_GL", "vulkan")
    with pytest.raises(RenderError, match="allowed: egl, osmesa, glfw"):
        Renderer(model, data, width=32, height=32)
    monkeypatch.setenv("MUJOCO_GL", "glfw")  # no display here: a RenderError, never a bare crash
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # glfw warns that it could not initialise
        try:
            Renderer(model, data, width=32, height=32).close()
        except RenderError as err:
            assert "MUJOCO_GL=egl" in str(err)
    monkeypatch.delenv("MUJOCO_GL")
    Renderer(model, data, width=32, height=32).close()  # unset means egl


def test_video_is_written_whole_and_reads_back(scene, tmp_path):
    model, data = scene
    path = tmp_path / "clips" / "walk.mp4"
    frames = []
    with Renderer(model, data, width=65, height=49) as renderer, VideoWriter(path, fps=10) as video:
        for i in range(6):
            data.qpos[0] = 0.1 * i
            mujoco.mj_forward(model, data)
            frames.append(renderer.frame())
            video.append(frames[-1])
            assert not path.exists()  # nothing at the final path until the video is complete
    read = imageio.mimread(path)
    assert len(read) == 6
    assert read[0].shape == (50, 66, 3)  # padded to even sizes for H.264
    assert np.abs(read[3][:49, :65].astype(float) - frames[3]).mean() < 12  # lossy but the same picture
    assert [p.name for p in path.parent.iterdir()] == ["walk.mp4"]


def test_failed_or_empty_video_leaves_no_file(tmp_path):
    path = tmp_path / "broken.mp4"
    with pytest.raises(ZeroDivisionError), VideoWriter(path) as video:
        video.append(np.zeros((16, 16, 3), np.uint8))
        _ = 1 / 0
    with pytest.raises(RenderError, match="no frames"), VideoWriter(path):
        pass
    with pytest.raises(RenderError, match="differs"), VideoWriter(path) as video:
        video.append(np.zeros((16, 16, 3), np.uint8))
        video.append(np.zeros((8, 16, 3), np.uint8))
    with pytest.raises(ConfigError, match=".mp4"):
        VideoWriter(tmp_path / "clip.gif")
    assert list(tmp_path.iterdir()) == []


def test_importing_the_package_defaults_mujoco_to_egl():
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    code = "import quadrupedgpt, mujoco; print(mujoco.GLContext.__module__)"
    cmd = [sys.executable, "-c", code]
    out = subprocess.run(cmd, check=False, env=env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "mujoco.egl"
