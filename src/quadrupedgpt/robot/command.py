"""The command a Go2's motor drivers take: per joint a position, a velocity, two gains and a feed-forward
torque (the ``motor_cmd`` entries of Unitree's ``LowCmd``: ``q``, ``dq``, ``kp``, ``kd``, ``tau``).

The driver closes the PD loop itself, at its own rate, on its own encoder:

    tau_joint = tau + kp (q - q_measured) + kd (dq - dq_measured)

so a late command (a slow link, a busy computer) delays the set-points and the feed-forward torque, never
the feedback. Joint order FL, FR, RL, RR x (hip, thigh, calf), as everywhere in the project.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadrupedgpt.errors import RobotError

_FIELDS = ("q", "dq", "kp", "kd", "tau")


@dataclass(frozen=True)
class MotorCommand:
    """(12,) arrays: set-point ``q`` (rad) and ``dq`` (rad/s), gains ``kp`` (N m/rad) and ``kd``
    (N m s/rad), feed-forward ``tau`` (N m)."""

    q: np.ndarray
    dq: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    tau: np.ndarray

    def __post_init__(self) -> None:
        for name in _FIELDS:
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape == ():
                value = np.full(12, float(value))
            if value.shape != (12,) or not np.all(np.isfinite(value)):
                raise RobotError(f"motor command {name} must be 12 finite numbers (FL, FR, RL, RR x hip, thigh, "
                                 f"calf), got {getattr(self, name)!r}")
            object.__setattr__(self, name, value)
        if np.any(self.kp < 0) or np.any(self.kd < 0):
            raise RobotError(f"motor command gains must be >= 0, got kp {self.kp}, kd {self.kd}")

    @classmethod
    def torques(cls, tau: np.ndarray) -> MotorCommand:
        """Pure torque control: no gains, the torque ``tau`` as it is."""
        return cls(q=0.0, dq=0.0, kp=0.0, kd=0.0, tau=tau)

    def torque(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """The joint torques (12,) the driver applies at measured ``q``, ``dq``."""
        return self.tau + self.kp * (self.q - q) + self.kd * (self.dq - dq)
