"""LSS configuration: one frozen dataclass, the single source of truth for a decision."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from typing import Any, Literal

from quadrupedgpt.adaptation.halving import HalvingConfig
from quadrupedgpt.errors import ConfigError
from quadrupedgpt.locomotion.episode import EpisodeConfig


@dataclass(frozen=True)
class LSSConfig:
    """How one LSS decision is made.

    ``fallback``: what a parameter whose location fell back is searched over (``full``: its whole
    range, the safe default; ``medium``: the medium level only). ``selection_seeds``: the terrain seeds
    every candidate is simulated on (more than one: robust selection by the mean). ``halving``: None
    simulates the full grid for ``control_steps``; otherwise successive halving whose last rung must
    equal ``control_steps``. ``max_candidates`` refuses grids that would take too long.
    ``centre_candidate`` (past the paper): the centre of the located ranges, which the paper's grid
    rarely contains and which is what the reasoner's own numeric answer would be, is a candidate too.
    ``edge_rounds`` (past the paper): how many times edge search may look one sampling interval past a
    located range whose edge the winner sits on (:mod:`.edge`); 0 samples inside the ranges only, as
    the paper does. ``edge_keep``: the fraction of neighbours that survive edge search's early rung
    (at least three).
    """

    control_steps: int = 250
    selection_seeds: tuple[int, ...] = (0,)
    fallback: Literal["full", "medium"] = "full"
    halving: HalvingConfig | None = field(default_factory=HalvingConfig)
    tie_tol: float = 1e-6
    max_candidates: int = 5000
    centre_candidate: bool = True
    edge_rounds: int = 1
    edge_keep: float = 1 / 3
    # what the simulated robot senses and is in every episode (ground, state, model, varied dynamics)
    episode: EpisodeConfig = field(default_factory=EpisodeConfig)

    def __post_init__(self) -> None:
        if self.control_steps < 1:
            raise ConfigError("control_steps must be >= 1")
        if not self.selection_seeds:
            raise ConfigError("selection_seeds needs at least one seed")
        if self.fallback not in ("full", "medium"):
            raise ConfigError(f"fallback must be 'full' or 'medium', got {self.fallback!r}")
        if self.halving is not None and self.halving.rungs[-1] != self.control_steps:
            raise ConfigError(f"the last halving rung ({self.halving.rungs[-1]}) must equal control_steps "
                              f"({self.control_steps})")
        if not 0.0 < self.edge_keep < 1.0:
            raise ConfigError(f"edge_keep must be in (0, 1), got {self.edge_keep}")
        if self.edge_rounds < 0:
            raise ConfigError(f"edge_rounds must be >= 0, got {self.edge_rounds}")
        if self.tie_tol < 0 or self.max_candidates < 1:
            raise ConfigError("tie_tol must be >= 0 and max_candidates >= 1")

    def to_dict(self) -> dict[str, Any]:
        out = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "episode"}
        out = {k: asdict(v) if hasattr(v, "__dataclass_fields__") else v for k, v in out.items()}
        return {**out, "conditions": self.episode.conditions()}


def halving_for(control_steps: int, keep: float = 0.1) -> HalvingConfig:
    """The default schedule scaled to an episode length: 3/10 and all of ``control_steps``, the early
    rung scored from 3/25 of it on."""
    rungs = sorted({max(1, 3 * control_steps // 10), control_steps})
    return HalvingConfig(rungs=tuple(rungs), keep=keep, early_from_step=3 * control_steps // 25)
