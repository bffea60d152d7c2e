"""Is the simulation still to be trusted? MuJoCo's own warnings and finiteness checks.

MuJoCo does not raise when a state blows up: it prints a warning, counts it in ``data.warning`` and,
for a bad position, velocity or acceleration, resets the whole state to the model's home pose and
goes on. Read naively, a blown-up episode then looks like a robot standing at the origin ("no fall").
:func:`unstable_reason` reads those counters and the state, the sensor readings and the torques a
controller computed from them, and says why the simulation can no longer be trusted, or None.
Callers end their episode or skill with a distinct ``unstable`` outcome: never a fall, never a success.
"""

from __future__ import annotations

from dataclasses import fields, is_dataclass
from typing import Any

import mujoco
import numpy as np

#: MuJoCo warnings after which the simulated state is not the one the physics would give
UNSTABLE_WARNINGS = {
    mujoco.mjtWarning.mjWARN_BADQPOS: "bad joint positions (NaN, Inf or huge): MuJoCo reset the state",
    mujoco.mjtWarning.mjWARN_BADQVEL: "bad velocities (NaN, Inf or huge): MuJoCo reset the state",
    mujoco.mjtWarning.mjWARN_BADQACC: "bad accelerations (NaN, Inf or huge): MuJoCo reset the state",
    mujoco.mjtWarning.mjWARN_BADCTRL: "bad controls (NaN, Inf or huge): MuJoCo zeroed them",
    mujoco.mjtWarning.mjWARN_CONTACTFULL: "too many contacts: some were dropped",
    mujoco.mjtWarning.mjWARN_CNSTRFULL: "too many constraints: some were dropped",
    mujoco.mjtWarning.mjWARN_INERTIA: "an inertia matrix is not positive definite",
}


_WARN_IDS = np.array([int(w) for w in UNSTABLE_WARNINGS])


def mujoco_warnings(data: mujoco.MjData) -> dict[str, int]:
    """The unstable-making warnings MuJoCo counted since the last reset (name -> count)."""
    numbers = data.warning.number
    return {w.name.removeprefix("mjWARN_"): int(numbers[int(w)]) for w in UNSTABLE_WARNINGS if numbers[int(w)] > 0}


#: MuJoCo's mjMAXVAL: larger magnitudes count as bad, as MuJoCo itself counts them
MAX_VALUE = 1e10


def _finite(*arrays: Any) -> bool:
    """Every value finite and below MAX_VALUE in magnitude (NaN fails the comparison)."""
    return all(np.size(a) == 0 or bool(np.abs(a).max() < MAX_VALUE) for a in arrays)


def _nonfinite_fields(state: Any) -> list[str]:
    if not is_dataclass(state):
        return []
    values = [(f.name, getattr(state, f.name)) for f in fields(state)]
    arrays = [(n, v) for n, v in values if isinstance(v, (float, np.ndarray))]
    if _finite(*(v for _, v in arrays)):
        return []
    return [n for n, v in arrays if not _finite(v)]


def unstable_reason(data: mujoco.MjData, state: Any = None, torques: Any = None) -> str | None:
    """Why the simulation in ``data`` is not to be trusted, or None (a few microseconds when it is).

    Checks, in order: MuJoCo's warning counters (:data:`UNSTABLE_WARNINGS`), non-finite or huge
    (above :data:`MAX_VALUE`) ``qpos``, ``qvel`` or ``qacc``, non-finite or huge fields of the sensor reading ``state`` (a dataclass such as
    :class:`~quadrupedgpt.robot.base.RobotState`) and non-finite ``torques``."""
    numbers = data.warning.number
    if numbers[_WARN_IDS].any():
        w = next(w for w in UNSTABLE_WARNINGS if numbers[int(w)] > 0)
        return (f"MuJoCo warning {w.name.removeprefix('mjWARN_')} ({UNSTABLE_WARNINGS[w]}; "
                f"{int(numbers[int(w)])} time(s))")
    if not _finite(data.qpos, data.qvel, data.qacc):
        bad = [n for n in ("qpos", "qvel", "qacc") if not _finite(getattr(data, n))]
        return f"non-finite or huge simulator state ({', '.join(bad)})"
    bad = _nonfinite_fields(state)
    if bad:
        return f"non-finite sensor readings ({', '.join(bad)})"
    if torques is not None and not _finite(np.asarray(torques, dtype=float)):
        return "the controller computed non-finite torques"
    return None
