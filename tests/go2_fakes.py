"""Fakes at the hardware boundary of the real Go2: a sport client that records calls and a state feed.

:class:`FakeGo2` stands in for the robot's sport service: each call is recorded with the fake time; a
motion call sets the posture the robot would then report (body height, attitude, feet). ``sleep(dt)``
advances the fake clock and publishes one ``rt/sportmodestate``-shaped message per call, unless the
feed is cut (``feed_on = False``). Messages use Unitree's field names and leg order (FR, FL, RR, RL).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

# (body height m, roll, pitch rad) that each sport motion leaves the fake robot in
POSTURES = {"standing": (0.32, 0.0, 0.0), "sitting": (0.20, 0.0, -0.45), "lying": (0.08, 0.0, 0.0),
            "fallen": (0.10, 1.4, 0.0)}
AFTER = {"StandUp": "standing", "BalanceStand": "standing", "RiseSit": "standing", "RecoveryStand": "standing",
         "Sit": "sitting", "StandDown": "lying", "Damp": "lying"}


def quat_rp(roll: float, pitch: float) -> list[float]:
    """(w, x, y, z) of R_y(pitch) R_x(roll)."""
    cr, sr, cp, sp = np.cos(roll / 2), np.sin(roll / 2), np.cos(pitch / 2), np.sin(pitch / 2)
    return [cp * cr, cp * sr, sp * cr, -sp * sr]


@dataclass
class FakeGo2:
    time_s: float = 100.0
    posture: str = "standing"
    feed_on: bool = True
    calls: list[tuple[str, tuple, float]] = field(default_factory=list)
    robot: object = None            # the RealGo2 whose on_state_msg receives the messages
    return_code: int = 0
    euler_roll: float = 0.0
    paw_up: bool = False

    # -- the clock and the state feed ------------------------------------------------------------
    def clock(self) -> float:
        return self.time_s

    def sleep(self, dt: float) -> None:
        self.time_s += dt
        if self.posture == "hello":
            self.paw_up = True
        if self.feed_on and self.robot is not None:
            self.robot.on_state_msg(self.message())

    def message(self) -> SimpleNamespace:
        height, roll, pitch = POSTURES["standing" if self.posture == "hello" else self.posture]
        roll += self.euler_roll
        # Unitree order FR, FL, RR, RL; the FR paw goes up during Hello
        feet = np.array([[0.19, -0.14, -height], [0.19, 0.14, -height], [-0.19, -0.14, -height],
                         [-0.19, 0.14, -height]])
        if self.paw_up:
            feet[0, 2] += 0.12
        return SimpleNamespace(
            stamp=SimpleNamespace(sec=int(self.time_s), nanosec=0), error_code=0, mode=1, progress=0.0,
            gait_type=0, foot_raise_height=0.08, position=[1.0, 2.0, height], body_height=height,
            velocity=[0.0, 0.0, 0.0], yaw_speed=0.0, range_obstacle=[0.0] * 4, foot_force=[20, 21, 22, 23],
            foot_position_body=feet.ravel().tolist(), foot_speed_body=[0.0] * 12,
            imu_state=SimpleNamespace(quaternion=quat_rp(roll, pitch), gyroscope=[0.0, 0.0, 0.1],
                                      accelerometer=[0.0, 0.0, 9.8], rpy=[roll, pitch, 0.0], temperature=30))

    # -- the sport client ------------------------------------------------------------------------
    def _record(self, name: str, *args: float) -> int:
        self.calls.append((name, args, self.time_s))
        return self.return_code

    def names(self) -> list[str]:
        return [c[0] for c in self.calls]

    def Move(self, vx: float, vy: float, vyaw: float) -> int:
        return self._record("Move", vx, vy, vyaw)

    def Euler(self, roll: float, pitch: float, yaw: float) -> int:
        self.euler_roll = roll
        return self._record("Euler", roll, pitch, yaw)

    def Hello(self) -> int:
        self.posture, self.paw_up = "hello", False
        return self._record("Hello")

    def __getattr__(self, name: str):
        if name in AFTER or name in ("Stretch", "StopMove"):
            def motion() -> int:
                if name in AFTER:
                    self.posture, self.paw_up = AFTER[name], False
                return self._record(name)
            return motion
        raise AttributeError(name)
