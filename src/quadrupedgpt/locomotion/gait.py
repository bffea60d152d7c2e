"""Gait clock and desired contact states (Walk These Ways conventions).

The clock phase t ∈ [0, 1) advances by f·dt. Foot i has phase φ_i = (t + θ_i) mod 1 with θ_i from the
gait's timing offsets; it is in stance for φ_i < duty (0.5) and swings for the rest of the cycle.
The smoothed desired contact is

    C_cmd(φ) = Φ(φ)(1 − Φ(φ − d)) + Φ(φ − 1)(1 − Φ(φ − d − 1)),   Φ = normal CDF with std κ = 0.07,

which is ≈1 in stance, ≈0 in swing and blends over ~±2κ around the switches.
"""

from __future__ import annotations

import math

import numpy as np

from quadrupedgpt.behavior import Gait

KAPPA = 0.07
DUTY = 0.5

_SQRT2 = math.sqrt(2.0)
_erf = np.vectorize(math.erf, otypes=[float])


def _normal_cdf(x: np.ndarray, std: float) -> np.ndarray:
    return 0.5 * (1.0 + _erf(np.asarray(x, dtype=float) / (std * _SQRT2)))


def desired_contact(foot_phase: np.ndarray, kappa: float = KAPPA, duty: float = DUTY) -> np.ndarray:
    """Smoothed desired contact state in [0, 1] for each foot phase (cycles)."""
    p = np.mod(foot_phase, 1.0)
    return (_normal_cdf(p, kappa) * (1 - _normal_cdf(p - duty, kappa))
            + _normal_cdf(p - 1, kappa) * (1 - _normal_cdf(p - duty - 1, kappa)))


class GaitClock:
    """Phase bookkeeping for one gait at one frequency; the frequency and gait may change on the fly."""

    def __init__(self, gait: Gait = Gait.TROT, freq_hz: float = 3.0, phase: float = 0.0):
        self.gait = Gait.parse(gait)
        self.freq_hz = float(freq_hz)
        self.phase = float(phase) % 1.0

    def advance(self, dt_s: float) -> None:
        self.phase = (self.phase + self.freq_hz * dt_s) % 1.0

    def foot_phases(self, dt_ahead_s: float = 0.0) -> np.ndarray:
        """(4,) phase of each foot (FL, FR, RL, RR), ``dt_ahead_s`` seconds from now."""
        return (self.phase + self.freq_hz * dt_ahead_s + self.gait.foot_phase_offsets) % 1.0

    def in_stance(self, dt_ahead_s: float = 0.0) -> np.ndarray:
        return self.foot_phases(dt_ahead_s) < DUTY

    def contact_schedule(self, n: int, dt_s: float) -> np.ndarray:
        """(n, 4) bool: planned stance of each foot at the next n steps of ``dt_s`` (step 0 = now)."""
        t = np.arange(n)[:, None] * dt_s * self.freq_hz
        return ((self.phase + t + self.gait.foot_phase_offsets[None, :]) % 1.0) < DUTY

    def swing_progress(self) -> np.ndarray:
        """(4,) progress through swing in [0, 1) (0 for stance feet)."""
        p = self.foot_phases()
        return np.where(p >= DUTY, (p - DUTY) / (1 - DUTY), 0.0)

    def stance_progress(self) -> np.ndarray:
        p = self.foot_phases()
        return np.where(p < DUTY, p / DUTY, 0.0)

    @property
    def stance_duration_s(self) -> float:
        return DUTY / self.freq_hz

    @property
    def swing_duration_s(self) -> float:
        return (1 - DUTY) / self.freq_hz
