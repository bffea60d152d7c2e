"""Sampling: the uniform grid at the paper's intervals inside the located ranges, all permutations.

For each numeric parameter the candidate values are ``PARAM_SPECS[name].grid(lo, hi)`` (from ``lo`` in
steps of the sampling interval, ``hi`` included when it falls on the grid). The candidates are the
Cartesian product of those axes, all with the located gait, in a fixed order (the first parameter
varies slowest), so a candidate's index identifies it for a given location.

Example: a location of medium height (0.20–0.30 m: 3 values), low frequency (2.0–2.5 Hz: 2.0, 2.2,
2.4), neutral pitch (3 values), medium swing (0.11, 0.13, 0.15) and medium width (0.21, 0.26) gives
3 · 3 · 3 · 3 · 2 = 162 candidates.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping

import numpy as np

from quadrupedgpt.adaptation.errors import AdaptationError
from quadrupedgpt.behavior import NUMERIC_PARAMS, PARAM_SPECS, BehaviorParams, Gait

Ranges = Mapping[str, tuple[float, float]]


def grid_axes(ranges: Ranges) -> dict[str, np.ndarray]:
    """The sampled values of every numeric parameter inside its range."""
    missing = [n for n in NUMERIC_PARAMS if n not in ranges]
    if missing:
        raise AdaptationError(f"ranges lack {missing}; every parameter of {list(NUMERIC_PARAMS)} needs one")
    axes = {}
    for name in NUMERIC_PARAMS:
        lo, hi = ranges[name]
        axes[name] = PARAM_SPECS[name].grid(float(lo), float(hi))
    return axes


def count_candidates(ranges: Ranges) -> int:
    """How many permutations :func:`candidate_grid` gives, without building them."""
    return math.prod(len(v) for v in grid_axes(ranges).values())


def candidate_grid(ranges: Ranges, gait: Gait | str = Gait.TROT) -> list[BehaviorParams]:
    """Every permutation of the grid values, with ``gait``."""
    axes = grid_axes(ranges)
    gait = Gait.parse(gait)
    return [BehaviorParams(gait=gait, **dict(zip(NUMERIC_PARAMS, (float(x) for x in combo))))
            for combo in itertools.product(*(axes[n] for n in NUMERIC_PARAMS))]


def with_centre(candidates: list[BehaviorParams], ranges: Ranges,
                gait: Gait | str = Gait.TROT) -> list[BehaviorParams]:
    """``candidates`` and, last, the centre of ``ranges`` (each parameter at the middle of its range)
    unless it is one of them already."""
    centre = BehaviorParams(gait=Gait.parse(gait),
                            **{n: round((float(ranges[n][0]) + float(ranges[n][1])) / 2, 6) for n in NUMERIC_PARAMS})
    return candidates if centre in candidates else [*candidates, centre]


def full_table_ranges() -> dict[str, tuple[float, float]]:
    """The full range of every parameter (what a parameter falls back to under policy ``full``)."""
    return {name: spec.full_range for name, spec in PARAM_SPECS.items()}


def quintile_points(lo: float, hi: float) -> list[float]:
    """Five evenly spaced points of a range, both ends included (the ablation's "selected range")."""
    return [round(lo + (hi - lo) * k / 4, 6) for k in range(5)]


def level_midpoints(name: str) -> list[float]:
    """The midpoint of each of the five levels of a parameter (the ablation's "Determining")."""
    return [round((lo + hi) / 2, 6) for lo, hi in PARAM_SPECS[name].levels]
