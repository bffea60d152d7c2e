"""Per-foot friction pyramids: the map's normal under each foot, the convex MPC keeping every foot's
force inside the pyramid about that normal, and the Go2 on uneven ground in MuJoCo."""

from dataclasses import replace

import numpy as np
import pytest

from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.estimation.senses import SensingConfig
from quadrupedgpt.locomotion.episode import EpisodeConfig, run_episode
from quadrupedgpt.locomotion.mpc import ConvexMPC, MPCConfig, SRBModel, friction_pyramid, slope_mu
from quadrupedgpt.locomotion.mpc_controller import MPCControllerConfig
from quadrupedgpt.locomotion.terrain_estimate import map_normals
from quadrupedgpt.robot import go2
from quadrupedgpt.terrain import get_terrain


def test_pyramid_contains_the_normal_and_excludes_forces_past_the_friction_angle():
    mu = 0.6
    for n in ([0.0, 0.0, 1.0], [-np.sin(0.7), 0.0, np.cos(0.7)], [0.3, -0.4, 0.866]):
        n = np.asarray(n) / np.linalg.norm(n)
        rows = friction_pyramid(n[None], mu)[0]
        assert np.all(rows @ n < 0)
        t1 = np.cross([0.0, 1.0, 0.0], n)
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(n, t1)
        for t in (t1, -t1, t2, -t2):
            assert np.max(rows @ (n + 0.99 * mu * t)) < 0     # just inside a face
            assert np.max(rows @ (n + 1.01 * mu * t)) > 0     # just outside it
    # the vertical normal gives |f_x| <= mu f_z, |f_y| <= mu f_z
    flat = friction_pyramid(np.array([[0.0, 0.0, 1.0]]), mu)[0]
    assert np.allclose(flat, [[1, 0, -mu], [-1, 0, -mu], [0, 1, -mu], [0, -1, -mu]])


def test_map_normals_of_a_plane_and_of_a_ridge():
    plane = lambda x, y: 0.5 * np.asarray(x) - 0.25 * np.asarray(y) + 1.0
    xy = np.array([[[0.2, 0.1], [1.0, -2.0]], [[-3.0, 0.5], [0.0, 0.0]]])
    n = map_normals(plane, xy, 0.03)
    assert n.shape == (2, 2, 3)
    assert np.allclose(n, np.array([-0.5, 0.25, 1.0]) / np.linalg.norm([-0.5, 0.25, 1.0]))
    # on the crest of a symmetric ridge the two sides cancel: the normal is vertical
    ridge = lambda x, y: -np.abs(np.asarray(x)) + 0.0 * np.asarray(y)
    assert np.allclose(map_normals(ridge, np.array([[0.0, 0.3]]), 0.03), [[0.0, 0.0, 1.0]])
    # on its flank, 10 cm from the crest, the slope is -1
    assert np.allclose(map_normals(ridge, np.array([[0.1, 0.0]]), 0.03),
                       [[1.0, 0.0, 1.0] / np.sqrt(2.0)])
    # 2 cm from a 0.2 m step edge, on either side, a foot stands on a level tread (central
    # differences would see a slope of 0.2 / 0.06)
    step = lambda x, y: np.where(np.asarray(x) < 1.0, 0.2, 0.0) + 0.0 * np.asarray(y)
    assert np.allclose(map_normals(step, np.array([[0.98, 0.0], [1.02, 0.0]]), 0.03), [[0, 0, 1], [0, 0, 1]])


def test_mpc_keeps_each_force_inside_the_pyramid_of_its_own_foot():
    """Standing with one foot on a 40 degree face: with per-foot normals that foot's force lies in the
    pyramid about the face's normal (a vertical force would slide down it); with one normal it does not."""
    mpc = ConvexMPC(SRBModel(go2.TOTAL_MASS_KG, go2.INERTIA_BODY.copy()), MPCConfig())
    n_h = mpc.cfg.horizon
    com = np.array([0.0, 0.0, 0.3])
    x0 = np.concatenate([np.zeros(3), com, np.zeros(6)])
    xref = np.tile(x0, (n_h, 1))
    feet = np.array([[0.19, 0.14, 0.0], [0.19, -0.14, 0.0], [-0.19, 0.14, 0.0], [-0.19, -0.14, 0.0]])
    r = feet - com
    contact = np.ones((n_h, 4), dtype=bool)
    a = np.radians(40.0)
    normals = np.tile([0.0, 0.0, 1.0], (4, 1))
    normals[0] = [-np.sin(a), 0.0, np.cos(a)]         # the front-left foot on a face rising forward
    f = mpc.solve(x0, xref, r, contact, normals)
    rows = friction_pyramid(normals, mpc.cfg.mu)
    assert np.all(np.einsum("fkc,fc->fk", rows, f) <= 1e-2 * np.abs(f[:, 2:3]) + 1e-3)
    assert f[:, 2].sum() == pytest.approx(go2.TOTAL_MASS_KG * 9.81, rel=0.05)   # it still holds the body
    # the face's normal leans 40 degrees back; inside a pyramid of half-angle atan(0.6) = 31 degrees
    # about it the force leans back at least 9 degrees (f_x <= -tan 9 deg f_z), not straight up
    assert f[0, 2] > 5.0 and f[0, 0] <= -np.tan(np.radians(40.0) - np.arctan(0.6)) * f[0, 2] * 0.99
    one = mpc.solve(x0, xref, r, contact)                # the single vertical normal
    assert np.max(friction_pyramid(normals[:1], mpc.cfg.mu)[0] @ one[0]) > 0


def test_a_qp_past_its_iteration_cap_keeps_the_last_good_forces():
    """Standing with a foot on the 40 degree face converges in 2 of proxsuite's iterations; capped at 1
    the solve counts a failure and returns the last good forces (none yet: zero), not an unconverged answer."""
    a = np.radians(40.0)
    normals = np.tile([0.0, 0.0, 1.0], (4, 1))
    normals[0] = [-np.sin(a), 0.0, np.cos(a)]
    com = np.array([0.0, 0.0, 0.3])
    x0 = np.concatenate([np.zeros(3), com, np.zeros(6)])
    feet = np.array([[0.19, 0.14, 0.0], [0.19, -0.14, 0.0], [-0.19, 0.14, 0.0], [-0.19, -0.14, 0.0]])
    forces = {}
    for cap in (1, 2, MPCConfig().qp_max_iter):
        mpc = ConvexMPC(SRBModel(go2.TOTAL_MASS_KG, go2.INERTIA_BODY.copy()), MPCConfig(qp_max_iter=cap))
        contact = np.ones((mpc.cfg.horizon, 4), dtype=bool)
        forces[cap] = (mpc.solve(x0, np.tile(x0, (mpc.cfg.horizon, 1)), feet - com, contact, normals), mpc.failures)
    assert forces[1][1] == 1 and np.all(forces[1][0] == 0.0)
    assert forces[2][1] == 0 and forces[2][0][:, 2].sum() == pytest.approx(go2.TOTAL_MASS_KG * 9.81, rel=0.05)
    assert np.allclose(forces[2][0], forces[MPCConfig().qp_max_iter][0])


LSS_UNEVEN = BehaviorParams.from_dict({"body_height_m": 0.3, "step_freq_hz": 2.4, "body_pitch_rad": 0.0,
                                       "swing_height_m": 0.16, "stance_width_m": 0.29, "gait": "trot"})


@pytest.mark.parametrize("seed", [1009])
def test_go2_crosses_uneven_ground_where_one_friction_pyramid_falls(seed):
    """On this benchmark seed a front foot slid down a steep face under a force that was inside the
    body plane's pyramid but not its own; the per-foot pyramids carry the robot across. (Seed 1007, the
    other one found on the former contact settings, no longer falls with the plane's pyramid on the
    official model's contact.)"""
    terrain = get_terrain("uneven_ground", seed=seed)
    # the start these seeds were found on, the terrain's heights and the simulator's state (the
    # controller's own mechanics, as benchmarks/friction_ablation measured them)
    cfg = EpisodeConfig(start_offset_m=0.02, start_yaw_rad=0.05, sensing=SensingConfig(ground="truth", state="truth"))
    r = run_episode(terrain, LSS_UNEVEN, seed, cfg)
    assert not r.fell and r.distance_m > 4.0 and r.metrics["r_vxy"] > 80
    one = MPCControllerConfig(local_normal_m=None)
    r0 = run_episode(terrain, LSS_UNEVEN, seed, replace(cfg, controller=one))
    assert r0.fell and r0.distance_m < 1.0


def test_slope_mu_is_mu_on_gentle_ground_and_the_slope_plus_margin_on_steep_ground():
    flat = [0.0, 0.0, 1.0]
    gentle = np.array([-0.3, 0.0, 1.0]) / np.linalg.norm([-0.3, 0.0, 1.0])      # rise 0.3 over run 1
    steep = np.array([0.0, 0.5, 1.0]) / np.linalg.norm([0.0, 0.5, 1.0])         # rise 0.5 over run 1
    n = np.array([flat, gentle, steep])
    assert np.allclose(slope_mu(n, 0.4, None), [0.4, 0.4, 0.4])
    assert np.allclose(slope_mu(n, 0.4, 0.2), [0.4, 0.5, 0.7])
    # one mu per normal: the steep foot's pyramid admits a force leaning 0.69 of its normal force
    rows = friction_pyramid(n, slope_mu(n, 0.4, 0.2))
    t = np.cross(n[2], np.cross([0.0, 1.0, 0.0], n[2]))
    t /= np.linalg.norm(t)
    assert np.max(rows[2] @ (n[2] + 0.69 * t)) < 0 < np.max(rows[0] @ (n[0] + 0.69 * np.array([0, 1.0, 0])))


def test_the_mpc_holds_the_body_on_a_slope_steeper_than_its_friction_only_with_the_margin():
    """Standing on a 0.5 slope (26.6 degrees) needs a friction of 0.5: planned with mu 0.4 the forces
    cannot hold the body still along the slope; with the slope's margin they do."""
    a = np.arctan(0.5)
    normal = np.array([-np.sin(a), 0.0, np.cos(a)])
    feet = np.array([[0.19, 0.14, 0.095], [0.19, -0.14, 0.095], [-0.19, 0.14, -0.095], [-0.19, -0.14, -0.095]])
    com = np.array([0.0, 0.0, 0.3])
    for margin, holds in ((None, False), (0.2, True)):
        mpc = ConvexMPC(SRBModel(go2.TOTAL_MASS_KG, go2.INERTIA_BODY.copy()), MPCConfig(mu=0.4, mu_slope_margin=margin))
        n_h = mpc.cfg.horizon
        x0 = np.concatenate([np.zeros(3), com, np.zeros(6)])
        f = mpc.solve(x0, np.tile(x0, (n_h, 1)), feet - com, np.ones((n_h, 4), bool), np.tile(normal, (4, 1)))
        # the body holds still when the forces sum to its weight, straight up
        net = f.sum(axis=0)
        assert (abs(net[0]) < 0.02 * net[2]) == holds
