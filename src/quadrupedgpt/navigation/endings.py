"""How a navigate_to ends: one enum, read by the navigation loop, the navigate_to skill and the agent.

``reached``: within the success radius of the goal instance on the robot's own map. ``timeout``: not
within the walk's time. ``fell``: a fall after the allowed stand_up recoveries. ``no_reachable_goal``:
the goal is on the map but walled in by cost-1 cells, and nothing reachable is left to explore.
``not_found``: everything reachable was explored and the goal was not seen (the reason says what was
seen instead). ``through_not_done``: the walk could not go through a category the instruction named.
``camera_lost``: the camera or the segmenter stopped delivering. ``unstable``: the simulation stopped
being trustworthy (:mod:`quadrupedgpt.robot.health`).
"""

from __future__ import annotations

import enum


class Ending(str, enum.Enum):
    REACHED = "reached"
    TIMEOUT = "timeout"
    FELL = "fell"
    NO_REACHABLE_GOAL = "no_reachable_goal"
    NOT_FOUND = "not_found"
    THROUGH_NOT_DONE = "through_not_done"
    CAMERA_LOST = "camera_lost"
    UNSTABLE = "unstable"

    @property
    def final(self) -> bool:
        """Whether asking again cannot change it: the target is walled in or not there."""
        return self in FINAL_ENDINGS


#: endings after which the agent stops instead of re-planning
FINAL_ENDINGS = frozenset({Ending.NO_REACHABLE_GOAL, Ending.NOT_FOUND})
