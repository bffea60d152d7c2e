"""The simulated Go2's varied dynamics: foot friction, a payload, motor strength, control latency and
the scale of the sensor noise, drawn per episode from ranges (domain randomisation).

Where MuJoCo reads each one:

- friction: both Go2 models give the foot spheres ``priority="1"``, so a foot contact uses the foot
  geom's friction (sliding, torsional, rolling) whatever the ground says; the draw scales the sliding
  coefficient of the four foot geoms (the model's 0.8 becomes ``foot_friction``).
- payload: a box of ``payload_kg`` (0.30 x 0.18 x 0.06 m, uniform density) welded on the back of the
  base, its centre ``PAYLOAD_POS_M`` in the base frame; it adds mass and inertia and moves the centre
  of mass, as a real load does. It does not collide.
- motor strength: every actuator's gear is multiplied by ``motor_strength``, so a commanded torque
  tau becomes ``motor_strength * tau`` at the joint (the command range, what the controller thinks it
  has, is unchanged).
- latency: torques act ``latency_s`` after they were commanded, rounded to whole physics steps
  (:class:`~quadrupedgpt.robot.sim.SimGo2` keeps the queue).
- sensor noise: a factor on the default sensor noise (read by the simulated sensors).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import mujoco
import numpy as np

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.robot.base import LEGS

# what a value may be at all (a draw's range must lie inside)
LIMITS = {"foot_friction": (0.05, 2.0), "payload_kg": (0.0, 10.0), "motor_strength": (0.5, 1.5),
          "latency_s": (0.0, 0.1), "sensor_noise": (0.0, 10.0)}
PAYLOAD_POS_M = (-0.02, 0.0, 0.09)
PAYLOAD_SIZE_M = (0.30, 0.18, 0.06)


def _check_range(name: str, value: object, low: float, high: float) -> tuple[float, float]:
    if (not isinstance(value, (tuple, list)) or len(value) != 2
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)):
        raise ConfigError(f"randomization range {name} must be two numbers [low, high], got {value!r}")
    lo, hi = float(value[0]), float(value[1])
    if not (math.isfinite(lo) and math.isfinite(hi) and low <= lo <= hi <= high):
        raise ConfigError(f"randomization range {name} = [{lo}, {hi}] must satisfy {low} <= low <= high <= {high}")
    return lo, hi


@dataclass(frozen=True)
class Dynamics:
    """One draw of the varied dynamics; the defaults are the nominal robot."""

    foot_friction: float = 0.8
    payload_kg: float = 0.0
    motor_strength: float = 1.0
    latency_s: float = 0.0
    sensor_noise: float = 1.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            lo, hi = LIMITS[f.name]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (lo <= float(v) <= hi):
                raise ConfigError(f"dynamics {f.name} = {v!r} must be a number in [{lo}, {hi}]")
            object.__setattr__(self, f.name, float(v))

    @property
    def nominal(self) -> bool:
        return self == Dynamics()

    def latency_steps(self, dt_s: float) -> int:
        return int(round(self.latency_s / dt_s))

    def to_dict(self) -> dict[str, float]:
        return {k: round(v, 4) for k, v in asdict(self).items()}


@dataclass(frozen=True)
class DynamicsRanges:
    """Uniform ranges of :class:`Dynamics` (issue 14's: friction 0.4-1.0, payload 0-5 kg, motor
    strength +-10 %, latency 0-20 ms, sensor noise 0.5-1.5 x the default)."""

    foot_friction: tuple[float, float] = (0.4, 1.0)
    payload_kg: tuple[float, float] = (0.0, 5.0)
    motor_strength: tuple[float, float] = (0.9, 1.1)
    latency_s: tuple[float, float] = (0.0, 0.02)
    sensor_noise: tuple[float, float] = (0.5, 1.5)

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, _check_range(f.name, getattr(self, f.name), *LIMITS[f.name]))

    def draw(self, rng: np.random.Generator) -> Dynamics:
        """One :class:`Dynamics`, each field uniform in its range (in field order, from ``rng``)."""
        return Dynamics(**{f.name: float(rng.uniform(*getattr(self, f.name))) for f in fields(self)})


def apply_to_spec(spec: mujoco.MjSpec, dynamics: Dynamics) -> None:
    """Write ``dynamics`` into a Go2 ``spec`` (foot friction, payload, motor strength); latency and
    sensor noise act at run time."""
    feet = [g for g in spec.geoms if g.name in LEGS]
    if len(feet) != 4:
        raise ConfigError(f"the model has {len(feet)} foot geoms named {LEGS}; varied dynamics need all four")
    for g in feet:
        g.friction = [dynamics.foot_friction, g.friction[1], g.friction[2]]
    if dynamics.payload_kg > 0:
        base = spec.body("base") or spec.body("base_link")
        if base is None:
            raise ConfigError("the model has no body named base (or base_link) to carry a payload")
        box = base.add_body(name="payload", pos=list(PAYLOAD_POS_M))
        box.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[s / 2 for s in PAYLOAD_SIZE_M],
                     mass=dynamics.payload_kg, contype=0, conaffinity=0, group=2, rgba=[0.9, 0.5, 0.1, 1])
    for a in spec.actuators:
        a.gear = [a.gear[0] * dynamics.motor_strength, *a.gear[1:]]
