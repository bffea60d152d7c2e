"""Errors of the adaptation package (LSS, its executors and its cache)."""

from quadrupedgpt.errors import ConfigError, QuadrupedGPTError


class AdaptationError(QuadrupedGPTError):
    """LSS could not reach a decision (no candidates, every simulation failed, a bad cache entry)."""


class ExecutorError(ConfigError):
    """An unknown executor name, or an executor that cannot start (for example Ray not installed)."""
