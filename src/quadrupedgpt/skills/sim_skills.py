"""The built-in skills on the simulated Go2, each a physically simulated motion with a measured outcome.

| skill | motion | success, measured |
|---|---|---|
| sit_down | rear hips down, nose up, front legs straight | rear of the base ≤ 0.20 m, pitch ≤ −0.25 rad |
| stand_up | back to the 0.30 m stance; after a fall, self-righting first (:mod:`.recovery`) | height ≥ 0.26 m, roll and pitch within 0.08 rad |
| squat_down | body lowered to 0.15 m, level | height ≤ 0.18 m, roll and pitch within 0.08 rad |
| lift_up_paw | weight onto three legs, front-right paw up, held, put down | paw ≥ 0.08 m up, posture kept |
| shake_body | body rolls ±0.25 rad four times over planted feet | roll amplitude ≥ 0.12 rad, ≥ 6 sign changes, standing |
| speaking | speech to WAV (espeak-ng) or a record, posture held meanwhile | always (the text is recorded) |
| greet | lift_up_paw with a wave, then speaking("Hello!") | the paw's check |

Poses are in :mod:`quadrupedgpt.skills.poses`; thresholds in :class:`SkillChecks`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from quadrupedgpt.robot.base import LEGS
from quadrupedgpt.skills import poses as P
from quadrupedgpt.skills.measure import (
    BodyMeasure,
    is_sitting,
    is_standing,
    oscillation_amplitude,
    zero_crossings,
)
from quadrupedgpt.skills.recovery import needs_recovery, recover
from quadrupedgpt.skills.registry import Posture, SkillCall
from quadrupedgpt.skills.runner import Outcome
from quadrupedgpt.skills.sim_runner import MotionLog, SimSkill, SimSkillRunner


@dataclass(frozen=True)
class SkillChecks:
    """Success thresholds (m, rad)."""

    stand_min_height_m: float = 0.26
    level_tol_rad: float = 0.08          # against the feet's support plane (skills.measure)
    max_support_slope_rad: float = 0.4
    squat_max_height_m: float = 0.18
    paw_min_height_m: float = 0.08
    shake_min_amplitude_rad: float = 0.12
    shake_min_crossings: int = 6


CHECKS = SkillChecks()
PAW_LEG = LEGS.index("FR")


def _fail_on_fall(log: MotionLog) -> Outcome | None:
    return Outcome(False, log.fell, log.summary()) if log.fell else None


def _level(m: BodyMeasure) -> bool:
    """Level on the support plane of the feet (``measure``'s docstring), to the skills' tolerance."""
    return m.tilt_on_support_rad <= CHECKS.level_tol_rad and m.support_steepness_rad <= CHECKS.max_support_slope_rad


def sit_down(r: SimSkillRunner, call: SkillCall) -> Outcome:
    log = r.move_through([P.SIT], [1.5])
    m = r.measure()
    if (bad := _fail_on_fall(log)) is not None:
        return bad
    ok = is_sitting(m, r.config.thresholds)
    return Outcome(ok, "" if ok else f"not sitting: rear {m.rear_height_m:.3f} m, pitch {m.pitch_rad:.3f} rad",
                   log.summary())


def stand_up(r: SimSkillRunner, call: SkillCall) -> Outcome:
    """Stand from any posture; a fallen robot (on a side, its back, propped) first rights itself, and
    so does one that started in no posture (a collapse) and did not get up with the plain stand."""
    fallen, collapsed = needs_recovery(r), r.posture() is None
    data: dict[str, Any] = {}
    if not fallen:
        # a walk that stopped mid-stride leaves a diagonal pair standing, which holds a trot but not a
        # slow stand: the lifted feet come down first, quickly
        lifted = not r.sensed().foot_contact.all()
        log = r.move_through([P.STAND], [0.4 if lifted else 1.5])
        m = r.measure()
        data = log.summary()
        if not collapsed and (bad := _fail_on_fall(log)) is not None:
            return bad
    if fallen or (collapsed and (data.get("fell") or not is_standing(m, r.config.thresholds))):
        rec, m = recover(r)
        data = {**rec.data, "plain_stand": data} if data else rec.data
        if not rec.ok:
            return Outcome(False, rec.reason, data)
    ok = m.height_m >= CHECKS.stand_min_height_m and _level(m)
    return Outcome(ok, "" if ok else f"not standing: height {m.height_m:.3f} m, roll {m.roll_rad:.3f}, "
                   f"pitch {m.pitch_rad:.3f} rad", data)


def squat_down(r: SimSkillRunner, call: SkillCall) -> Outcome:
    log = r.move_through([P.SQUAT], [1.5])
    m = r.measure()
    if (bad := _fail_on_fall(log)) is not None:
        return bad
    ok = m.height_m <= CHECKS.squat_max_height_m and _level(m)
    return Outcome(ok, "" if ok else f"not crouching: height {m.height_m:.3f} m, roll {m.roll_rad:.3f}, "
                   f"pitch {m.pitch_rad:.3f} rad", log.summary())


def _paw(r: SimSkillRunner, waves: int) -> Outcome:
    """Shift the weight, lift the front-right paw (waving it ``waves`` times), put it down, return."""
    start = r.posture()
    sitting = start == Posture.SITTING
    home = P.SIT if sitting else P.STAND
    shift, up, wave = (P.SIT_PAW_SHIFT, P.SIT_PAW_UP, P.SIT_PAW_WAVE) if sitting else \
        (P.PAW_SHIFT, P.PAW_UP, P.PAW_WAVE)
    log = r.move_through([shift, up], [1.0, 0.8], settle_s=0.0)
    if (bad := _fail_on_fall(log)) is not None:
        return bad
    up_log = r.move_through([wave, up] * waves, [0.35] * (2 * waves), settle_s=0.6)
    if (bad := _fail_on_fall(up_log)) is not None:
        return bad
    down = r.move_through([shift, home], [0.8, 1.0])
    if (bad := _fail_on_fall(down)) is not None:
        return bad
    paw_height = float(np.max(np.asarray(up_log.foot_heights_m)[:, PAW_LEG]))
    data = {"paw": LEGS[PAW_LEG], "paw_height_m": round(paw_height, 4),
            "max_joint_speed_rps": round(max(lg.max_joint_speed_rps for lg in (log, up_log, down)), 3),
            "peak_torque_ratio": round(max(lg.peak_torque_ratio for lg in (log, up_log, down)), 3)}
    end = r.posture()
    if paw_height < CHECKS.paw_min_height_m:
        return Outcome(False, f"paw reached only {paw_height:.3f} m (needs {CHECKS.paw_min_height_m})", data)
    if end != start:
        return Outcome(False, f"ended {end.value if end else 'in no posture'} instead of {start.value}", data)
    return Outcome(True, "", data)


def lift_up_paw(r: SimSkillRunner, call: SkillCall) -> Outcome:
    return _paw(r, waves=0)


def shake_body(r: SimSkillRunner, call: SkillCall) -> Outcome:
    rolls = [P.SHAKE_BASE.shifted(roll_rad=s * P.SHAKE_ROLL_RAD) for s in (1, -1) * 4]
    t0 = r.sim.time_s + 0.3
    log = r.move_through([P.SHAKE_BASE, *rolls, P.STAND], [0.3] + [0.2] * len(rolls) + [0.5])
    if (bad := _fail_on_fall(log)) is not None:
        return bad
    mask = log.between(t0, t0 + 0.2 * len(rolls) + 0.1)
    roll = np.asarray(log.roll_rad)[mask]
    amp, crossings = oscillation_amplitude(roll), zero_crossings(roll)
    m = r.measure()
    data = {**log.summary(), "roll_amplitude_rad": round(amp, 4), "roll_sign_changes": crossings}
    if amp < CHECKS.shake_min_amplitude_rad or crossings < CHECKS.shake_min_crossings:
        return Outcome(False, f"weak shake: roll amplitude {amp:.3f} rad, {crossings} sign changes", data)
    if not (m.height_m >= CHECKS.stand_min_height_m and _level(m)):
        return Outcome(False, "did not end standing level", data)
    return Outcome(True, "", data)


def speaking(r: SimSkillRunner, call: SkillCall) -> Outcome:
    record = r.speaker.say(call.args["text"])
    log = r.hold(min(record.duration_s, r.config.max_speech_hold_s))
    if (bad := _fail_on_fall(log)) is not None:
        return Outcome(False, bad.reason, {"speech": record.as_dict()})
    return Outcome(True, "", {"speech": record.as_dict()})


def greet(r: SimSkillRunner, call: SkillCall) -> Outcome:
    paw = _paw(r, waves=2)
    if not paw.ok:
        return paw
    said = speaking(r, SkillCall(name="speaking", args={"text": "Hello!"}))
    return Outcome(said.ok, said.reason, {**paw.data, **said.data})


SIM_SKILLS: dict[str, SimSkill] = {
    "sit_down": sit_down, "stand_up": stand_up, "squat_down": squat_down, "lift_up_paw": lift_up_paw,
    "shake_body": shake_body, "speaking": speaking, "greet": greet,
}
