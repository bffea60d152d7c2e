"""The ``Controller`` protocol and the velocity command.

A controller maps the robot state, a velocity command and behaviour parameters to a motor command
(:class:`~quadrupedgpt.robot.command.MotorCommand`: per joint set-points, PD gains and a feed-forward
torque, what a Go2's ``LowCmd`` carries) at the physics rate. The model-based default is :class:`~quadrupedgpt.locomotion.mpc_controller.MPCController`;
a learned policy (e.g. a Walk These Ways ONNX export) implements the same three methods, keeping its own
gait clock so that rewards can read the desired contact states.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.errors import ConfigError
from quadrupedgpt.robot.base import RobotState
from quadrupedgpt.robot.command import MotorCommand

MAX_VX_MPS, MAX_VY_MPS, MAX_WZ_RPS = 2.0, 1.0, 2.0


@dataclass(frozen=True)
class VelocityCommand:
    """Base-frame command: forward v_x (m/s), left v_y (m/s), yaw rate ω_z (rad/s)."""

    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0

    def __post_init__(self) -> None:
        for name, limit in (("vx", MAX_VX_MPS), ("vy", MAX_VY_MPS), ("wz", MAX_WZ_RPS)):
            value = getattr(self, name)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise ConfigError(f"velocity command {name} must be a number, got {value!r}") from None
            if not math.isfinite(value) or abs(value) > limit:
                raise ConfigError(f"velocity command {name}={value} must be finite and within ±{limit}")
            object.__setattr__(self, name, value)

    def as_array(self) -> np.ndarray:
        return np.array([self.vx, self.vy, self.wz])


@runtime_checkable
class Controller(Protocol):
    def reset(self, state: RobotState, params: BehaviorParams) -> None:
        """Start a new episode from ``state`` (the gait clock restarts)."""

    def compute(self, state: RobotState, command: VelocityCommand, params: BehaviorParams) -> MotorCommand:
        """The motor command for the next physics step (set-points, gains, feed-forward torques; a pure
        torque controller returns ``MotorCommand.torques(tau)``)."""

    def desired_contact(self) -> np.ndarray:
        """(4,) smoothed desired contact C_cmd of each foot at the current gait phase."""
