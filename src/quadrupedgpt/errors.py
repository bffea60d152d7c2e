"""The project's exceptions. Every error a user can cause is a :class:`QuadrupedGPTError`.

Messages say what was wrong and what is allowed, so that a CLI can print them as they are.
"""


class QuadrupedGPTError(Exception):
    """Base class of every error raised on purpose by this package."""


class ConfigError(QuadrupedGPTError, ValueError):
    """A configuration value, CLI flag or parameter is out of range or of the wrong kind."""


class RobotError(QuadrupedGPTError):
    """The robot (simulated or real) cannot do what was asked, or its state is invalid."""


class TerrainError(ConfigError):
    """An unknown terrain name or invalid terrain parameters."""


class ReasonerError(QuadrupedGPTError):
    """The reasoner (an LMM endpoint or the offline reasoner) gave no valid answer."""


class PerceptionError(QuadrupedGPTError):
    """Bad sensor input or a segmenter that cannot run."""


class PlanningError(QuadrupedGPTError):
    """No plan can be made (for example, an unreachable goal)."""


class SkillError(QuadrupedGPTError):
    """An unknown skill, bad skill arguments, or a failed precondition."""
