"""Stills of fall recoveries and a contact sheet (``docs/img/recovery.png``).

``python -m quadrupedgpt.skills.recovery_pictures out.png`` drops the simulated Go2 on its left side
and on its back (:func:`fallen_sim`), runs ``stand_up`` and keeps frames at fixed times from the side,
one row per case.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import mujoco
import numpy as np

from quadrupedgpt.render import Renderer, TrackingCamera
from quadrupedgpt.robot.sim import SimGo2
from quadrupedgpt.skills.pictures import contact_sheet
from quadrupedgpt.skills.sim_runner import SimSkillConfig, SimSkillRunner, standing_sim

CASES = {"left side down": (-1.57, 20.0), "on its back": (np.pi, 0.0)}
TIMES_S = (0.0, 0.8, 1.6, 2.4, 3.4, 4.6)


def fallen_sim(roll_rad: float, spring_kp: float = 0.0, settle_s: float = 1.5,
               pitch_rad: float = 0.0) -> SimGo2:
    """A Go2 in the standing pose released 0.2 m up (0.3 m when pitched) with its base rotated by
    R_y(pitch) R_x(roll) (an initial condition in ``qpos``), settled for ``settle_s``: joints passive,
    or held by weak springs of ``spring_kp`` N m/rad (a limp robot; fully passive, it does not stay on
    a side)."""
    sim = standing_sim()
    q0 = sim.state().q
    cr, sr, cp, sp = np.cos(roll_rad / 2), np.sin(roll_rad / 2), np.cos(pitch_rad / 2), np.sin(pitch_rad / 2)
    sim.data.qpos[3:7] = [cp * cr, cp * sr, sp * cr, -sp * sr]
    sim.data.qpos[2] = 0.3 if pitch_rad else 0.2
    mujoco.mj_forward(sim.model, sim.data)
    kd = 1.0 if spring_kp else 0.0
    for _ in range(round(settle_s / sim.control_dt_s)):
        state = sim.state()
        sim.apply_torques(spring_kp * (q0 - state.q) - kd * state.dq)
        sim.step()
    return sim


def _recovery_frames(sim: SimGo2, view: Renderer) -> tuple[dict[float, np.ndarray], bool]:
    """Frames at :data:`TIMES_S` after stand_up starts on ``sim``, and whether it succeeded."""
    t0, frames = sim.time_s, {0.0: view.frame()}

    def grab(s: SimGo2) -> None:
        for t in TIMES_S:
            if t not in frames and s.time_s - t0 >= t - 1e-9:
                frames[t] = view.frame()

    result = SimSkillRunner(sim, SimSkillConfig(callback_hz=50.0), on_step=grab).run("stand_up")
    return frames, result.ok


def recovery_stills(width: int = 320, height: int = 240) -> list[tuple[str, np.ndarray, bool]]:
    """(label, frame, ok) at :data:`TIMES_S` after stand_up starts, for each of :data:`CASES`."""
    out: list[tuple[str, np.ndarray, bool]] = []
    side = TrackingCamera(distance_m=1.3, azimuth_deg=110.0, elevation_deg=-20.0)
    for case, (roll, kp) in CASES.items():
        sim = fallen_sim(roll, kp)
        with Renderer(sim.model, sim.data, width, height, side) as view:
            frames, ok = _recovery_frames(sim, view)
            for t in TIMES_S:
                frame = frames[t] if t in frames else view.frame()
                out.append((f"{case}, t={t:.1f} s" + ("" if ok else " FAILED"), frame, ok))
    return out


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="PNG path of the contact sheet")
    args = parser.parse_args(argv)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    contact_sheet(recovery_stills(), columns=len(TIMES_S)).save(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
