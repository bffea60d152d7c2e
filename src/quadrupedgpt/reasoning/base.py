"""The :class:`Reasoner` protocol, its configuration, and the one registry of backends.

A backend is chosen by ``ReasonerConfig.backend``: ``"offline"`` (the embedded, deterministic
default) or ``"openai"`` (any OpenAI-compatible chat endpoint: OpenAI, vLLM, Ollama, llama.cpp).
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Sequence
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, Union, runtime_checkable

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.reasoning.models import (
    CategoryList,
    CostAssignment,
    NavigationTarget,
    ParamPrediction,
    Plan,
    RangeLocation,
    TerrainMatch,
)

if TYPE_CHECKING:
    import numpy as np
    from PIL import Image

    from quadrupedgpt.skills.registry import SkillSpec

#: An RGB image: an HxWx3 uint8 array, a PIL image, encoded PNG/JPEG bytes, or a file path.
ImageInput = Union["np.ndarray", "Image.Image", bytes, str, Path]


@runtime_checkable
class Reasoner(Protocol):
    """Every judgement the agent asks of an LMM. Results are validated models; failures raise
    :class:`~quadrupedgpt.errors.ReasonerError`."""

    name: str

    def locate_ranges(self, terrain: str, image: ImageInput | None = None) -> RangeLocation:
        """A level per behaviour parameter and a gait for the described terrain (majority vote)."""
        ...

    def predict_params(self, terrain: str, image: ImageInput | None = None,
                       prior: bool = False) -> ParamPrediction:
        """Numeric parameters ("Auto"; ``prior=True``: "Auto+prior"), averaged over samples."""
        ...

    def list_categories(self, image: ImageInput | None = None,
                        labels: Sequence[str] | None = None) -> CategoryList:
        """Object and terrain names in a view (the offline reasoner needs ``labels``)."""
        ...

    def assign_costs(self, categories: Sequence[str], instruction: str) -> CostAssignment:
        """A traversal cost in [0, 1] per category given the instruction."""
        ...

    def parse_goal(self, instruction: str) -> NavigationTarget:
        """The navigation target and the categories to go through or avoid."""
        ...

    def match_sim_terrain(self, description: str, image: ImageInput | None = None) -> TerrainMatch:
        """The closest benchmark terrain to a real scene."""
        ...

    def decompose(self, instruction: str, skills: Sequence[SkillSpec] | None = None) -> Plan:
        """An ordered list of validated skill calls (``skills``: the allowed subset, default all)."""
        ...


@dataclass(frozen=True)
class ReasonerConfig:
    """How to reach a reasoner. The API key is never part of the config: it comes from the
    environment (``QUADRUPEDGPT_LLM_API_KEY``, else ``OPENAI_API_KEY``)."""

    backend: str = "offline"
    base_url: str | None = None          # e.g. http://localhost:8000/v1 (vLLM)
    model: str = "gpt-4o"
    timeout_s: float = 60.0              # one HTTP request
    http_retries: int = 2                # retries of 429/5xx/timeouts/refused connections
    max_attempts: int = 3                # answers tried, feeding each validation error back
    budget_s: float = 90.0               # wall clock for one question: every retry and attempt
    max_tokens: int | None = None        # answer length bound (None: per question, see lmm_reasoner)
    offline_fallback: bool = False       # when the LMM gives no valid answer, the offline reasoner answers
    samples: int = 3                     # samples per behaviour question (the paper: 3)
    temperature: float = 0.7             # for the sampled behaviour questions
    structured_output: str = "auto"      # auto | json_schema | json_object | prompt
    image_max_side: int = 512
    cache_dir: str | None = None         # opt-in response cache
    embeddings: str = "auto"             # offline: auto | minilm | none

    def __post_init__(self) -> None:
        if self.backend not in REASONERS:
            raise ConfigError(f"unknown reasoner backend {self.backend!r}; allowed: {', '.join(REASONERS)}")
        if self.structured_output not in ("auto", "json_schema", "json_object", "prompt"):
            raise ConfigError("structured_output must be auto, json_schema, json_object or prompt")
        for name in ("samples", "max_attempts", "http_retries", "image_max_side"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < (0 if name == "http_retries" else 1):
                raise ConfigError(f"{name} must be a whole number >= {0 if name == 'http_retries' else 1}, "
                                  f"got {value!r}")
        for name in ("timeout_s", "budget_s", "temperature"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0 \
                    or (value == 0 and name != "temperature"):
                raise ConfigError(f"{name} must be a finite number > 0{' (temperature: >= 0)' * (name == 'temperature')}"
                                  f", got {value!r}")
        if self.max_tokens is not None and (not isinstance(self.max_tokens, int) or self.max_tokens < 1):
            raise ConfigError(f"max_tokens must be a whole number >= 1, got {self.max_tokens!r}")
        if not isinstance(self.model, str) or not self.model.strip() or len(self.model) > 200:
            raise ConfigError("the model name must be a non-empty string of at most 200 characters")
        if self.base_url is not None:
            check_base_url(self.base_url)
        if self.embeddings not in ("auto", "minilm", "none"):
            raise ConfigError("embeddings must be auto, minilm or none")

    def with_overrides(self, **changes: Any) -> ReasonerConfig:
        known = {f.name for f in fields(self)}
        bad = sorted(set(changes) - known)
        if bad:
            raise ConfigError(f"unknown reasoner option(s) {bad}; allowed: {sorted(known)}")
        return replace(self, **{k: v for k, v in changes.items() if v is not None})


def check_base_url(url: str) -> None:
    """ConfigError unless ``url`` is an http(s) URL with a host (credentials are never echoed)."""
    from urllib.parse import urlsplit

    try:
        parts = urlsplit(url.strip()) if isinstance(url, str) else None
        host = parts.hostname if parts is not None else None
        parts.port if parts is not None else None  # noqa: B018 (raises ValueError on a bad port)
    except ValueError:
        parts, host = None, None
    if parts is None or parts.scheme not in ("http", "https") or not host:
        scheme = parts.scheme if parts is not None else "?"
        raise ConfigError(f"--llm-base-url must be an http:// or https:// URL with a host, e.g. "
                          f"http://localhost:8000/v1 (got a {scheme or 'schemeless'} URL)")


# backend name -> "module:Class"; the class takes a ReasonerConfig.
REASONERS: dict[str, str] = {
    "offline": "quadrupedgpt.reasoning.offline.reasoner:OfflineReasoner",
    "openai": "quadrupedgpt.reasoning.lmm_reasoner:LMMReasoner",
}


def make_reasoner(config: ReasonerConfig | None = None) -> Reasoner:
    """Build the backend named by ``config.backend`` (behind the offline fallback when
    ``config.offline_fallback``)."""
    config = config or ReasonerConfig()
    module, cls = REASONERS[config.backend].split(":")
    reasoner = getattr(importlib.import_module(module), cls)(config)
    if config.offline_fallback and config.backend != "offline":
        from quadrupedgpt.reasoning.fallback import FallbackReasoner

        offline = make_reasoner(replace(config, backend="offline", offline_fallback=False))
        return FallbackReasoner(reasoner, offline)
    return reasoner
