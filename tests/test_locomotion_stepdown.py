"""The controller's step-down aids: the swing clearance over map edges, shin-clear footholds, the edge
watch that switches them on, and the Go2 walking off a 0.2 m drop in MuJoCo."""

from dataclasses import replace

import numpy as np
import pytest

from quadrupedgpt.estimation.senses import SensingConfig
from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.locomotion.episode import EpisodeConfig, run_episode
from quadrupedgpt.locomotion.mpc_controller import MPCController, MPCControllerConfig
from quadrupedgpt.locomotion.presets import expert_params
from quadrupedgpt.locomotion.swing import clearance_profile, swing_reference, swing_reference_clear
from quadrupedgpt.locomotion.terrain_estimate import shin_clear_footholds
from quadrupedgpt.terrain import terrain_from_dict


def step_down(x_edge=1.0, top=0.6, bottom=0.4):
    """A sharp step at x_edge (heights as a function), for hand-checked geometry."""
    return lambda x, y: np.where(np.asarray(x) < x_edge, top, bottom) + 0.0 * np.asarray(y)


def test_clearance_profile_holds_the_edge_height_within_a_foot_and_margin():
    h = step_down()
    u, z = clearance_profile(h, np.array([0.8, 0.0, 0.62]), np.array([1.2, 0.0, 0.42]), n=41,
                             foot_radius_m=0.02, margin_m=0.03)
    x = 0.8 + 0.4 * u
    # within 5 cm past the edge the foot must still clear the top (0.6 + 0.02 + 0.03)
    assert np.allclose(z[x <= 1.0 + 0.05 - 1e-9], 0.65)
    assert np.allclose(z[x >= 1.0 + 0.05 + 0.011], 0.45)


def test_lifted_swing_clears_the_edge_and_still_lands_on_the_foothold():
    h = step_down()
    p0, pf = np.array([0.85, 0.0, 0.62]), np.array([1.15, 0.0, 0.42])
    prof = clearance_profile(h, p0, pf, foot_radius_m=0.022, margin_m=0.03)
    for s in np.linspace(0, 1, 101):
        pos, _ = swing_reference_clear(p0, pf, s, 0.2, 0.09, prof)
        plain, _ = swing_reference(p0, pf, s, 0.2, 0.09)
        assert pos[2] >= plain[2] - 1e-12 and np.allclose(pos[:2], plain[:2])
        if s <= 0.85 and pos[0] <= 1.0 + 0.022:
            assert pos[2] >= 0.6 + 0.022 + 0.03 - 1e-9       # over the top near the edge
    end, v_end = swing_reference_clear(p0, pf, 1.0, 0.2, 0.09, prof)
    assert np.allclose(end, pf) and v_end[2] == pytest.approx(0.0)
    # no profile: the plain swing
    assert np.allclose(swing_reference_clear(p0, pf, 0.4, 0.2, 0.09, None)[0], swing_reference(p0, pf, 0.4, 0.2, 0.09)[0])


def test_footholds_move_past_a_drop_until_the_calf_clears_it():
    h = step_down()
    f, sign = shin_clear_footholds(h, np.array([[1.02, 0.0], [0.5, 0.0], [1.5, 0.0]]), 0.0, calf_cot=1.4,
                                   margin_m=0.0, step_m=0.02, max_shift_m=0.18)
    # the nearest clear spot for 1.02 is back on the top with the edge more than 4 cm ahead: 0.94
    # (0.98 and 0.96 see the drop 4 cm ahead); forward, the calf (rise 1.4 per unit run) must clear
    # the 0.2 m edge: behind 1.12 the nearest top sample (every 2 cm) is 0.98, 0.14 back, and
    # 1.4 * 0.14 = 0.196 < 0.2; behind 1.14 it is 0.16 back, 0.224 >= 0.2: 1.14, a shift of +0.12
    assert f[0, 0] == pytest.approx(0.94) and sign[0] == -1
    assert np.allclose(f[1:], [[0.5, 0.0], [1.5, 0.0]]) and np.all(sign[1:] == 0)
    fwd, s = shin_clear_footholds(h, np.array([[1.02, 0.0]]), 0.0, margin_m=0.0, prefer=np.array([1.0]))
    assert fwd[0, 0] == pytest.approx(1.14) and s[0] == 1
    # a smooth slope of rise 0.4 never moves a foothold
    slope = lambda x, y: 0.4 * np.asarray(x) + 0.0 * np.asarray(y)
    f2, _ = shin_clear_footholds(slope, np.array([[0.3, 0.1], [0.7, -0.1]]), 0.0)
    assert np.allclose(f2, [[0.3, 0.1], [0.7, -0.1]])


# the controller's own mechanics: on the terrain's heights and the simulator's state (where the aids
# were measured); the robot's own senses are tested in tests/estimation and test_locomotion
TRUTH = SensingConfig(ground="truth", state="truth")


def _edge_watch(terrain_name_or_dict, seconds=2.0):
    terrain = terrain_from_dict(terrain_name_or_dict)
    ctrls = []

    def factory(ground):
        ctrls.append(MPCController(ground_height=terrain.height_at))
        return ctrls[-1]

    active = []
    run_episode(terrain, expert_params("flat"), 0, EpisodeConfig(control_steps=int(seconds * 50), sensing=TRUTH,
                                                                 start_offset_m=0.02, start_yaw_rad=0.05),
                controller_factory=factory, on_control_step=lambda sim: active.append(ctrls[-1].step_down_active))
    return np.array(active)


def test_the_aids_wake_for_edges_only():
    assert not _edge_watch({"kind": "slope", "slope": 0.4, "platform_size_m": 0.8}).any()
    # 1 m treads: the first edge 0.5 m ahead of the start is beyond the 0.3 m watch of the feet for the
    # first ~0.5 s, then the aids wake (0.5 m treads keep them awake from the start on)
    stairs = _edge_watch({"kind": "stairs", "step_width_m": 1.0, "step_height_m": 0.1, "platform_size_m": 1.0})
    assert not stairs[:20].any() and stairs[20:].any()


def test_go2_walks_off_a_20cm_drop_which_the_plain_controller_does_not():
    drop = terrain_from_dict({"kind": "stairs", "step_width_m": 1.0, "step_height_m": 0.2, "platform_size_m": 1.0})
    cfg = EpisodeConfig(control_steps=200, command=VelocityCommand(vx=0.4), start_offset_m=0.02, start_yaw_rad=0.05,
                        sensing=TRUTH)
    plain = MPCControllerConfig(swing_clearance_m=None, shin_clearance=False, touchdown_hold_s=0.0)
    aided, unaided = [], []
    for seed in range(8):
        aided.append(run_episode(drop, expert_params("flat"), seed, cfg))
        unaided.append(run_episode(drop, expert_params("flat"), seed, replace(cfg, controller=plain)))
    # the 0.2 m step's edge lies 1.0 m ahead. Measured on the official contact settings: with the aids
    # no fall, 7 of 8 bases past the edge (0.94-1.48 m); without them none past it (0.69-0.97 m: the
    # front feet stall at the edge) and 3 falls (on the former contact settings: 1 fall in 8 with the
    # aids, 6 in 8 without)
    assert sum(r.fell for r in aided) <= 1
    assert sum(not r.fell and r.distance_m > 1.0 for r in aided) >= 6
    assert sum(r.distance_m > 1.0 for r in unaided) <= 1
