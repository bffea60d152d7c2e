"""Held-out phrasings for issue 15, written after the rules and not used to tune them.

Each row is what a person means. Rows the offline rules get wrong are kept, marked
``xfail(strict=True)``, so that the miss stays visible (and a fix shows up as XPASS).

The first batch (22 rows) passed 19 on first run. Two misses were one bug, a verb phrase after
"and" read as a further goal ("go to the table and jump" went to a "jump", "and open the door"
to the door); that was fixed in general (a further goal must look like a noun phrase, else the
words are refused), so those two rows no longer measure anything held out. The third miss stays:
the lexicon has "window" as a synonym of "wall". The second batch (12 rows) was written after
that fix and passed 12 on first run."""

from __future__ import annotations

import pytest

from quadrupedgpt.reasoning import plan_instruction
from quadrupedgpt.reasoning.models import goal_text
from quadrupedgpt.reasoning.offline.reasoner import OfflineReasoner

REFUSED = "refused"


def nav(goal, through=(), avoid=(), cautious=False):
    return ("navigate_to", goal, list(through), list(avoid), cautious)


def short(plan):
    if plan.refusal:
        return REFUSED
    return [nav(goal_text(c.args["goal"]), c.args["through"], c.args["avoid"], c.args["cautious"])
            if c.name == "navigate_to" else c.name for c in plan.skills]


HELD_OUT = [
    ("head to the sofa, then walk to the door", [nav("sofa"), nav("door")]),
    ("find the green plant and then the white bed", [nav("green plant"), nav("white bed")]),
    ("go to the box, afterwards to the chair, and finally sit down", [nav("box"), nav("chair"), "sit_down"]),
    ("go to the cabinet and the plant and the door", [nav("cabinet"), nav("plant"), nav("door")]),
    ("walk to the fourth chair", [nav("chair #4")]),
    ("find the 2nd blue box", [nav("blue box #2")]),
    ("go to the last red ball, then bark", [nav("red ball #-1"), "speaking"]),
    ("go to the table closest to the door", [nav("table near door")]),
    ("find the box beside the sofa and sit down", [nav("box near sofa"), "sit_down"]),
    ("go to the chair by the window", [nav("chair near window")]),
    ("go to the ball, the one closest to the bed", [nav("ball near bed")]),
    ("find the chairs, the second one", [nav("chair #2")]),
    ("go to the one by the door", REFUSED),
    ("go to the sofa, then fly to the moon", REFUSED),
    ("walk carefully to the box, then to the chair avoiding the grass",
     [nav("box", cautious=True), nav("chair", avoid=["grass"])]),
    ("cross the gravel to the plant, then go to the bed", [nav("plant", through=["gravel"]), nav("bed")]),
    ("go to the table and jump", REFUSED),
    ("thanks, now go to the sofa", [nav("sofa")]),
    ("sit next to the second chair", [nav("chair #2"), "sit_down"]),
    ("go to the door then the red box then the sofa", [nav("door"), nav("red box"), nav("sofa")]),
    ("find the ball and open the door", REFUSED),
    ("go to the sofa and then lie down next to the table", [nav("sofa"), nav("table"), "squat_down"]),
]
#: a second batch, written after the first batch's misses were fixed (see the module docstring)
HELD_OUT += [
    ("go to the plant and then to the second box", [nav("plant"), nav("box #2")]),
    ("find the third red chair, then the sofa", [nav("red chair #3"), nav("sofa")]),
    ("walk to the table, and then sit next to the bed", [nav("table"), nav("bed"), "sit_down"]),
    ("go to the ball nearest to the box", [nav("ball near box")]),
    ("approach the cabinet, then the plant without walking on the grass, then bark twice",
     [nav("cabinet"), nav("plant", avoid=["grass"]), "speaking", "speaking"]),
    ("find the clothes, the last one", [nav("clothes #-1")]),
    ("go to the bed and sing a song", REFUSED),
    ("go to the box and the ball, please", [nav("box"), nav("ball")]),
    ("go to the door after that the table", [nav("door"), nav("table")]),
    ("find the blue chair and the red chair", [nav("blue chair"), nav("red chair")]),
    ("go to the chair near the sofa, then to the box closest to the bed",
     [nav("chair near sofa"), nav("box near bed")]),
    ("go to the sofa then make coffee", REFUSED),
]
MISSES: set[str] = {"go to the chair by the window"}      # the lexicon reads window as wall


@pytest.fixture(scope="module")
def offline() -> OfflineReasoner:
    return OfflineReasoner()


@pytest.mark.parametrize("text, expected", [
    pytest.param(t, e, marks=pytest.mark.xfail(strict=True, reason="held-out miss")) if t in MISSES else (t, e)
    for t, e in HELD_OUT])
def test_held_out(offline, text, expected):
    assert short(plan_instruction(offline, text)) == expected
