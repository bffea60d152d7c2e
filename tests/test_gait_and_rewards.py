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
