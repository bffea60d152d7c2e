"""Behaviour parameters of the locomotion controller (paper Table "para_range", after Walk These Ways).

``BehaviorParams`` holds body height h_z, stepping frequency f, body pitch φ, foot stance width s_y,
foot swing height h_f and the gait (timing offsets θ between foot pairs). Each numeric parameter has
five levels (very low … very high); LSS locates a level per parameter and samples a grid at the
parameter's sampling interval inside it.

Values outside the table's full range raise :class:`~quadrupedgpt.errors.ConfigError`. Values inside
the table that the Go2's legs cannot reach (body height above ~0.36 m) are accepted here and clipped by
the controller with a warning (see ``locomotion.mpc_controller``).
"""

from __future__ import annotations

import enum
import math
from dataclasses import asdict, dataclass, replace
from typing import Any, Mapping

import numpy as np

from quadrupedgpt.errors import ConfigError


class Gait(str, enum.Enum):
    """Gaits as Walk These Ways timing offsets θ = (phase, offset, bound)."""

    PRONK = "pronk"
    TROT = "trot"
    BOUND = "bound"
    PACE = "pace"

    @property
    def offsets(self) -> tuple[float, float, float]:
        return _GAIT_OFFSETS[self]

    @property
    def foot_phase_offsets(self) -> np.ndarray:
        """Phase offset of each foot (FL, FR, RL, RR) added to the gait clock, in cycles."""
        phase, offset, bound = self.offsets
        return np.array([phase + offset + bound, offset, bound, phase]) % 1.0

    @classmethod
    def parse(cls, value: "str | Gait") -> "Gait":
        if isinstance(value, Gait):
            return value
        key = str(value).strip().lower()
        key = _GAIT_ALIASES.get(key, key)
        try:
            return cls(key)
        except ValueError:
            allowed = ", ".join(g.value for g in cls)
            raise ConfigError(f"unknown gait {value!r}; allowed: {allowed}") from None


_GAIT_OFFSETS = {
    Gait.PRONK: (0.0, 0.0, 0.0),
    Gait.TROT: (0.5, 0.0, 0.0),
    Gait.BOUND: (0.0, 0.5, 0.0),
    Gait.PACE: (0.0, 0.0, 0.5),
}
_GAIT_ALIASES = {"pronking": "pronk", "trotting": "trot", "bounding": "bound", "pacing": "pace"}


class Level(str, enum.Enum):
    """The five levels of the range table. Pitch levels are also spelled very_negative … very_positive."""

    VERY_LOW = "very_low"
    LOW = "low"
    MEDIUM = "medium"
    HIGH = "high"
    VERY_HIGH = "very_high"

    @property
    def index(self) -> int:
        return list(Level).index(self)

    @classmethod
    def parse(cls, value: "str | Level") -> "Level":
        if isinstance(value, Level):
            return value
        key = str(value).strip().lower().replace(" ", "_").replace("-", "_")
        key = _LEVEL_ALIASES.get(key, key)
        try:
            return cls(key)
        except ValueError:
            allowed = ", ".join(lv.value for lv in cls) + " (pitch: " + ", ".join(PITCH_LEVEL_NAMES) + ")"
            raise ConfigError(f"unknown level {value!r}; allowed: {allowed}") from None


PITCH_LEVEL_NAMES = ("very_negative", "negative", "neutral", "positive", "very_positive")
_LEVEL_ALIASES = dict(zip(PITCH_LEVEL_NAMES, (lv.value for lv in Level)))


@dataclass(frozen=True)
class ParamSpec:
    """One numeric behaviour parameter: its field name, symbol, unit, level ranges and grid step."""

    name: str
    symbol: str
    unit: str
    levels: tuple[tuple[float, float], ...]
    interval: float
    description: str

    @property
    def full_range(self) -> tuple[float, float]:
        return self.levels[0][0], self.levels[-1][1]

    def level_range(self, level: "Level | str") -> tuple[float, float]:
        return self.levels[Level.parse(level).index]

    def level_of(self, value: float) -> Level:
        """The level whose range holds ``value`` (a boundary value belongs to the upper level)."""
        lo, hi = self.full_range
        if not lo - 1e-9 <= value <= hi + 1e-9:
            raise ConfigError(f"{self.name}={value} is outside {lo}..{hi} {self.unit}")
        for i, (_, upper) in enumerate(self.levels):
            if value < upper - 1e-9:
                return list(Level)[i]
        return Level.VERY_HIGH

    def grid(self, lo: float, hi: float) -> np.ndarray:
        """Values from ``lo`` to ``hi`` (both included where they fall on the grid) at ``interval``."""
        if hi < lo:
            raise ConfigError(f"{self.name}: empty range {lo}..{hi}")
        n = int(math.floor((hi - lo) / self.interval + 1e-6))
        return np.round(lo + self.interval * np.arange(n + 1), 6)


PARAM_SPECS: dict[str, ParamSpec] = {
    spec.name: spec
    for spec in (
        ParamSpec("body_height_m", "h_z", "m",
                  ((0.10, 0.15), (0.15, 0.20), (0.20, 0.30), (0.30, 0.40), (0.40, 0.45)), 0.05,
                  "height of the base above the ground under it"),
        ParamSpec("step_freq_hz", "f", "Hz",
                  ((1.5, 2.0), (2.0, 2.5), (2.5, 3.0), (3.0, 3.5), (3.5, 4.0)), 0.2,
                  "gait cycles per second"),
        ParamSpec("body_pitch_rad", "phi", "rad",
                  ((-0.40, -0.24), (-0.24, -0.08), (-0.08, 0.08), (0.08, 0.24), (0.24, 0.40)), 0.08,
                  "body pitch, positive nose down (Walk These Ways convention)"),
        ParamSpec("swing_height_m", "h_f", "m",
                  ((0.03, 0.07), (0.07, 0.11), (0.11, 0.16), (0.16, 0.21), (0.21, 0.25)), 0.02,
                  "apex of the swing foot above its lift-off/touch-down height"),
        ParamSpec("stance_width_m", "s_y", "m",
                  ((0.05, 0.13), (0.13, 0.21), (0.21, 0.29), (0.29, 0.37), (0.37, 0.45)), 0.05,
                  "lateral distance between left and right feet"),
    )
}
NUMERIC_PARAMS = tuple(PARAM_SPECS)
_SYMBOLS = {spec.symbol: spec.name for spec in PARAM_SPECS.values()}


@dataclass(frozen=True)
class BehaviorParams:
    """One behaviour: numeric parameters in SI units plus a gait. Validated on construction."""

    body_height_m: float = 0.30
    step_freq_hz: float = 3.0
    body_pitch_rad: float = 0.0
    swing_height_m: float = 0.09
    stance_width_m: float = 0.28
    gait: Gait = Gait.TROT

    def __post_init__(self) -> None:
        object.__setattr__(self, "gait", Gait.parse(self.gait))
        for name, spec in PARAM_SPECS.items():
            value = getattr(self, name)
            try:
                value = float(value)
            except (TypeError, ValueError, OverflowError):
                raise ConfigError(f"{name} must be a finite number, got {value!r:.40}") from None
            lo, hi = spec.full_range
            if not math.isfinite(value) or not lo - 1e-9 <= value <= hi + 1e-9:
                raise ConfigError(
                    f"{name} ({spec.symbol}) = {value} is outside the allowed range {lo}..{hi} {spec.unit}"
                )
            object.__setattr__(self, name, value)

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "BehaviorParams":
        """Build from a mapping with field names or symbols (h_z, f, phi, s_y, h_f, gait).

        Strict: numbers must be numbers (``"0.25"`` and ``false`` are refused, not cast), the gait a
        name, and a parameter may be given once (``h_z`` and ``body_height_m`` together are refused)."""
        if not isinstance(data, Mapping):
            raise ConfigError(f"behaviour parameters must be a JSON object, got {type(data).__name__}")
        allowed = set(PARAM_SPECS) | set(_SYMBOLS) | {"gait"}
        unknown = sorted(str(k) for k in set(data) - allowed)
        if unknown:
            raise ConfigError(f"unknown behaviour parameter(s) {unknown}; allowed: {sorted(allowed)}")
        kwargs: dict[str, Any] = {}
        for key, value in data.items():
            name = _SYMBOLS.get(key, key)
            if name in kwargs:
                raise ConfigError(f"{name} is given twice (as {PARAM_SPECS[name].symbol} and as {name}); "
                                  "give it once")
            if name == "gait":
                if not isinstance(value, (str, Gait)):
                    raise ConfigError(f"gait must be a name ({', '.join(g.value for g in Gait)}), got {value!r:.40}")
            elif isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise ConfigError(f"{name} ({PARAM_SPECS[name].symbol}) must be a number, got "
                                  f"{type(value).__name__} {value!r:.40}")
            kwargs[name] = value
        return cls(**kwargs)

    @classmethod
    def midpoint(cls, gait: "Gait | str" = Gait.TROT) -> "BehaviorParams":
        """Every parameter at the middle of its full range (the paper's FIXED baseline)."""
        mids = {name: round(sum(spec.full_range) / 2, 6) for name, spec in PARAM_SPECS.items()}
        return cls(gait=Gait.parse(gait), **mids)

    def replace(self, **changes: Any) -> "BehaviorParams":
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["gait"] = self.gait.value
        return d

    def levels(self) -> dict[str, Level]:
        return {name: spec.level_of(getattr(self, name)) for name, spec in PARAM_SPECS.items()}
