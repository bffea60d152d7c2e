"""Errors of the navigation layer."""

from __future__ import annotations

from quadrupedgpt.errors import QuadrupedGPTError


class NavigationError(QuadrupedGPTError):
    """navigate_to cannot start or run: a bad instruction, world or configuration."""
