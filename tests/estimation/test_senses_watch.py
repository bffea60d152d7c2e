"""The senses' watch over what the map does not know: a stale or blind depth camera stops the robot,
ground not yet seen ahead slows it, and walking on seen ground is left alone (MuJoCo Go2, flat ground)."""

from __future__ import annotations

import numpy as np
import pytest

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.estimation.senses import RobotSenses, SensingConfig, WatchConfig
from quadrupedgpt.locomotion.episode import EpisodeConfig, make_sim, run_episode
from quadrupedgpt.locomotion.presets import expert_params
from quadrupedgpt.robot.depth_camera import DepthCamera
from quadrupedgpt.terrain import get_terrain

PARAMS = expert_params("flat")
STEPS = 125          # 2.5 s at 50 Hz


def _walk_recording_speed(config: EpisodeConfig = EpisodeConfig(control_steps=STEPS)):
    speeds = []
    result = run_episode("flat", PARAMS, 0, config, on_control_step=lambda sim: speeds.append(sim.state().base_lin_vel_body[0]))
    return result, np.array(speeds)


def test_seen_ground_is_walked_at_full_speed():
    result, vx = _walk_recording_speed()
    assert result.ending == "completed" and result.events == []
    assert vx[-25:].mean() > 0.85            # 1 m/s commanded, the last 0.5 s


def test_camera_that_stops_delivering_stops_the_robot(monkeypatch):
    real = DepthCamera.render

    def dies_at_1s(self, data):             # frames come, then only NaN (a camera that hung up)
        frame = real(self, data)
        return frame if data.time < 1.0 else np.full_like(frame, np.nan)

    monkeypatch.setattr(DepthCamera, "render", dies_at_1s)
    result, vx = _walk_recording_speed()
    assert result.ending == "completed", result.fall_reason
    assert any("no usable frame" in e for e in result.events) and any("0% valid" in e for e in result.events)
    assert vx[35:50].mean() > 0.8            # walking before the fault (0.7-1.0 s) ...
    assert abs(vx[-25:]).mean() < 0.1        # ... standing 1 s after it


def test_camera_that_fails_from_the_start_never_lets_the_robot_walk(monkeypatch):
    monkeypatch.setattr(DepthCamera, "render", lambda self, data: None)
    result, vx = _walk_recording_speed(EpisodeConfig(control_steps=60))
    assert result.ending == "completed" and abs(result.distance_m) < 0.1
    assert any("frame of shape None" in e for e in result.events)


def test_unseen_ground_ahead_caps_the_speed():
    terrain = get_terrain("flat")
    sim = make_sim(terrain, 0, PARAMS)
    senses = RobotSenses(sim, SensingConfig(), seed=0)
    try:
        state = senses.start()
        limit = senses.speed_limit
        ahead = np.array([1.0, 0.0])
        assert limit(state, ahead) == np.inf                  # the start area and the first frame
        m = senses.mapper.map
        xs, _ = m.cell_centers()                              # (columns, rows)
        m.height[:, xs - state.base_pos[0] > 0.15] = np.nan   # forget everything 0.15 m ahead and on
        assert limit(state, ahead) == WatchConfig().unknown_speed_mps
        assert limit(state, -ahead) == np.inf                 # behind it is still known
        assert limit(state, 0.2 * ahead) == np.inf            # slow already: no cap
        assert any("not yet seen" in e for e in senses.events)
    finally:
        senses.close()


def test_watch_settings_are_checked():
    with pytest.raises(ConfigError, match="min_known"):
        WatchConfig(min_known=2.0)
