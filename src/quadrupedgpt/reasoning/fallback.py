"""The offline fallback, only when asked for (``ReasonerConfig.offline_fallback``, ``--llm-offline-fallback``):
a question the LMM gave no valid answer to (every attempt failed, or the endpoint failed) is answered
by the offline reasoner instead, with a warning in the log and, where the answer has one, in its
``warnings``. Without it such a question is a clear :class:`~quadrupedgpt.errors.ReasonerError`:
a decision that needs the LMM (LSS's ranges above all) is never made from silent defaults.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any

from quadrupedgpt.errors import ReasonerError

log = logging.getLogger(__name__)
_METHODS = ("locate_ranges", "predict_params", "list_categories", "assign_costs", "parse_goal",
            "match_sim_terrain", "decompose")


class FallbackReasoner:
    """``primary``'s answers, or ``offline``'s where ``primary`` raises a ReasonerError."""

    def __init__(self, primary: Any, offline: Any) -> None:
        self.primary, self.offline = primary, offline
        self.name = primary.name
        self.config = getattr(primary, "config", None)
        self.fallbacks = 0

    def __getattr__(self, name: str) -> Any:      # preflight, drain_attempts, _ask, client, ...
        return getattr(self.primary, name)

    def _answer(self, method: str, *args: Any, **kwargs: Any) -> Any:
        try:
            return getattr(self.primary, method)(*args, **kwargs)
        except ReasonerError as exc:
            note = f"the LMM gave no valid answer ({str(exc)[:200]}); the offline reasoner answered instead"
            log.warning("%s: %s", method, note)
            self.fallbacks += 1
            result = getattr(self.offline, method)(*args, **kwargs)
            if hasattr(result, "warnings"):
                result = result.model_copy(update={"warnings": [*result.warnings, note]})
            return result


def _forward(method: str) -> Callable[..., Any]:
    def call(self: FallbackReasoner, *args: Any, **kwargs: Any) -> Any:
        return self._answer(method, *args, **kwargs)
    call.__name__ = method
    return call


for _m in _METHODS:
    setattr(FallbackReasoner, _m, _forward(_m))
