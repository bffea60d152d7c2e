import math

import numpy as np
import pytest

from quadrupedgpt.behavior import Gait
from quadrupedgpt.locomotion.gait import GaitClock, desired_contact
from quadrupedgpt.locomotion.rewards import step_metrics


def test_desired_contact_is_smoothed_step():
    c = desired_contact(np.array([0.25, 0.75, 0.0, 0.5]))
    assert c[0] == pytest.approx(1.0, abs=1e-3)      # mid stance
    assert c[1] == pytest.approx(0.0, abs=1e-3)      # mid swing
    assert c[2] == pytest.approx(0.5, abs=1e-3)      # touch-down: half way
    assert c[3] == pytest.approx(0.5, abs=1e-3)      # lift-off: half way
    # one kappa into stance: Phi(1) = 0.8413
    assert desired_contact(np.array([0.07]))[0] == pytest.approx(0.8413, abs=1e-3)


def test_clock_schedule_and_frequency():
    clock = GaitClock(Gait.TROT, freq_hz=2.0)
    sched = clock.contact_schedule(8, 0.0625)       # 8 steps = half a cycle at 2 Hz
    assert sched[0].tolist() == [False, True, True, False]
    assert sched[4].tolist() == [True, False, False, True]
    clock.advance(0.5)
    assert clock.phase == pytest.approx(0.0)
    assert clock.swing_duration_s == pytest.approx(0.25)


def test_rewards_hand_computed():
    cmd = np.array([1.0, 0.0, 0.0])
    c = np.array([1.0, 0.0, 0.0, 1.0])
    force = np.array([[0, 0, 50.0], [0, 0, 10.0], [0, 0, 0.0], [0, 0, 40.0]])
    vel = np.array([[0.0, 0, 0], [1.0, 0, 0], [0, 0, 0], [2.0, 0, 0]])
    m = step_metrics(np.array([0.5, 0.0]), 0.5, cmd, c, force, vel)
    assert m.r_vxy == pytest.approx(math.exp(-0.25 / 0.25))
    assert m.r_wz == pytest.approx(math.exp(-0.25 / 0.25))
    assert m.r_cf == pytest.approx((math.exp(-100 / 100) + 1.0) / 2)
    assert m.r_cv == pytest.approx((1.0 + math.exp(-4 / 10)) / 2)
    perfect = step_metrics(np.array([1.0, 0.0]), 0.0, cmd, np.ones(4), np.zeros((4, 3)), np.zeros((4, 3)))
    assert perfect.as_tuple() == (1.0, 1.0, 1.0, 1.0)


def test_foothold_adaptation_steps_off_a_bump_edge():
    from quadrupedgpt.locomotion.terrain_estimate import adapt_footholds

    def bump(x, y):  # a 0.1 m smooth step centred at x = 0.5
        return 0.05 * (1 + np.tanh((np.asarray(x) - 0.5) / 0.01))

    moved = adapt_footholds(bump, np.array([[0.5, 0.0], [0.0, 0.0]]))
    assert abs(moved[0, 0] - 0.5) >= 0.03        # off the edge, onto a flat part
    np.testing.assert_allclose(moved[1], [0.0, 0.0])  # already flat: stays


def test_ground_plane_from_feet_on_a_slope():
    from quadrupedgpt.locomotion.terrain_estimate import GroundPlane, MapGround

    slope = 0.2
    feet = np.array([[0.2, 0.14, 0.04], [0.2, -0.14, 0.04], [-0.2, 0.14, -0.04], [-0.2, -0.14, -0.04]])
    plane = GroundPlane(feet)
    assert plane.height(0.1, 0.0) == pytest.approx(0.02)
    pitch, roll = plane.pitch_roll(0.0)
    assert pitch == pytest.approx(-math.atan(slope)) and roll == pytest.approx(0.0)
    ground = MapGround(lambda x, y: slope * np.asarray(x))
    ground.update(np.array([1.0, 0.0]), 0.0)
    assert ground.height(1.5, 0.3) == pytest.approx(0.3)
    assert ground.pitch_roll(0.0)[0] == pytest.approx(-math.atan(slope))
