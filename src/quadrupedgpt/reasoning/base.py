"""The :class:`Reasoner` protocol, its configuration, and the one registry of backends.

A backend is chosen by ``ReasonerConfig.backend``: ``"offline"`` (the embedded, deterministic
default) or ``"openai"`` (any OpenAI-compatible chat endpoint: OpenAI, vLLM, Ollama, llama.cpp).
"""

from __future__ import annotations

import importlib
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
    timeout_s: float = 60.0
    http_retries: int = 2                # retries of 429/5xx/timeouts, by the openai SDK
    max_attempts: int = 3                # answers tried, feeding each validation error back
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
        if self.samples < 1 or self.max_attempts < 1 or self.timeout_s <= 0 or self.http_retries < 0:
            raise ConfigError("samples and max_attempts must be >= 1, timeout_s > 0, http_retries >= 0")
        if self.embeddings not in ("auto", "minilm", "none"):
            raise ConfigError("embeddings must be auto, minilm or none")

    def with_overrides(self, **changes: Any) -> ReasonerConfig:
        known = {f.name for f in fields(self)}
        bad = sorted(set(changes) - known)
        if bad:
            raise ConfigError(f"unknown reasoner option(s) {bad}; allowed: {sorted(known)}")
        return replace(self, **{k: v for k, v in changes.items() if v is not None})


# backend name -> "module:Class"; the class takes a ReasonerConfig.
REASONERS: dict[str, str] = {
    "offline": "quadrupedgpt.reasoning.offline.reasoner:OfflineReasoner",
    "openai": "quadrupedgpt.reasoning.lmm_reasoner:LMMReasoner",
}


def make_reasoner(config: ReasonerConfig | None = None) -> Reasoner:
    """Build the backend named by ``config.backend``."""
    config = config or ReasonerConfig()
    module, cls = REASONERS[config.backend].split(":")
    return getattr(importlib.import_module(module), cls)(config)
