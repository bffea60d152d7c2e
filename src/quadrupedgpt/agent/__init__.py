"""The agent: an instruction in, skills executed on a robot with feedback, a trace out.

``core`` (the feedback loop), ``navigation`` (navigate_to registered on the runner, with the run's one
map), ``session`` (a simulated Go2 in a world), ``trace`` and ``report`` (what happened), ``rerun``
(a Rerun recording), ``cli`` and ``chat`` (the ``run`` and ``chat`` commands). Nothing outside this
package and the entry points (``cli.py``, ``bench``) imports from it.
"""

from quadrupedgpt.agent.core import Agent, AgentConfig

__all__ = ["Agent", "AgentConfig"]
