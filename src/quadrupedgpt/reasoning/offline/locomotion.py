"""Locomotion common sense of the offline reasoner: terrain words -> behaviour levels and a gait.

A description is classified into one of the benchmark terrains by keywords (the same reading gives
``match_sim_terrain``). Each terrain has a row of levels, written from legged-robot practice:

- stairs up: high body and high swing to clear 0.1 m risers, low frequency (time to place feet);
- stairs down: medium swing, low frequency, body pitched "negative", wider stance;
- uphill: low frequency, pitch "positive" (lean into the slope); downhill: pitch "negative" (lean
  back), wider stance. The signs follow the paper, whose LMM located -0.24...-0.08 rad for downward
  stairs (``behavior.py`` reads positive pitch as nose down, so negative leans the body back);
- uneven ground: high swing and body, low frequency, wider stance;
- flat: everything medium, low swing (efficient).

Numbers ("Auto") are the midpoints of the located levels; the "prior" variant uses the same table,
so for the offline reasoner Auto and Auto+prior coincide (the flag is recorded in the answer).
"""

from __future__ import annotations

import re

from quadrupedgpt.behavior import Gait, Level
from quadrupedgpt.reasoning.models import RangeLocation, TerrainMatch

L = Level
_P = ("body_height_m", "step_freq_hz", "body_pitch_rad", "swing_height_m", "stance_width_m")
LEVEL_TABLE: dict[str, tuple[Level, Level, Level, Level, Level]] = {
    "flat":            (L.MEDIUM, L.MEDIUM, L.MEDIUM, L.LOW, L.MEDIUM),
    "uphill_slope":    (L.MEDIUM, L.LOW, L.HIGH, L.MEDIUM, L.MEDIUM),
    "downhill_slope":  (L.MEDIUM, L.LOW, L.LOW, L.MEDIUM, L.HIGH),
    "upward_stairs":   (L.HIGH, L.LOW, L.MEDIUM, L.HIGH, L.MEDIUM),
    "downward_stairs": (L.MEDIUM, L.LOW, L.LOW, L.MEDIUM, L.HIGH),
    "uneven_ground":   (L.HIGH, L.LOW, L.MEDIUM, L.HIGH, L.HIGH),
}
_REASONS = {
    "flat": "flat ground: nominal posture, low swing for efficiency",
    "uphill_slope": "uphill: slower steps, body pitched to lean into the slope",
    "downhill_slope": "downhill: slower steps, body pitched back, wider stance for stability",
    "upward_stairs": "stairs up: high body and high swing to clear the risers, slower steps",
    "downward_stairs": "stairs down: slower steps, body pitched back, wider stance",
    "uneven_ground": "uneven ground: high swing and body to clear bumps, wider stance",
}
_STAIRS = re.compile(r"\b(stair|stairs|staircase|steps?|stairway|risers?)\b")
_SLOPE = re.compile(r"\b(slope|slopes|ramp|hill|hills|incline|inclined|decline|hillside|sloped|sloping)\b")
_UP = re.compile(r"\b(up|upward|upwards|uphill|ascend|ascending|climb|climbing|rising|rise|incline|"
                 r"inclined|upstairs)\b")
_DOWN = re.compile(r"\b(down|downward|downwards|downhill|descend|descending|decline|declining|"
                   r"falling|lower|downstairs)\b")
_UNEVEN = re.compile(r"\b(uneven|rough|rocky|rocks|bumpy|gravel|rubble|stones?|pebbles?|grass|grassy|"
                     r"lawn|sand|sandy|mattress|soft|foam|cushion|mud|muddy|snow|roots|irregular|"
                     r"broken|bumps|potholes?|debris|forest|trail)\b")


def classify(description: str) -> tuple[str, str]:
    """(benchmark terrain, why) for a free-text terrain description; unknown text reads as flat."""
    text = description.lower().replace("_", " ")
    up, down = bool(_UP.search(text)), bool(_DOWN.search(text))
    direction = "down" if down and not up else "up"
    if _STAIRS.search(text):
        terrain = "downward_stairs" if direction == "down" else "upward_stairs"
        why = "stairs" + ("" if up or down else " of unstated direction: read as going up (the harder case)")
    elif _SLOPE.search(text) or re.search(r"\b(uphill|downhill)\b", text):
        terrain = "downhill_slope" if direction == "down" else "uphill_slope"
        why = "a slope" + ("" if up or down else " of unstated direction: read as uphill")
    elif _UNEVEN.search(text):
        terrain, why = "uneven_ground", "rough or soft ground"
    else:
        terrain, why = "flat", "no stairs, slope or rough ground mentioned: flat"
    return terrain, why


def locate(description: str) -> RangeLocation:
    """The level row of the terrain that ``description`` reads as."""
    terrain, why = classify(description)
    levels = dict(zip(_P, LEVEL_TABLE[terrain]))
    return RangeLocation(levels=levels, gait=Gait.TROT, reason=f"{why}; {_REASONS[terrain]}")


def match(description: str) -> TerrainMatch:
    """The benchmark terrain for a description."""
    terrain, why = classify(description)
    return TerrainMatch(terrain=terrain, reason=why)
