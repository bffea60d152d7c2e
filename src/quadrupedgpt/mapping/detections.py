"""Segmenter output as the mapper takes it: one bool mask per category, with optional attributes.

The mapper does not depend on any segmenter: it takes a plain ``{category: mask}`` dict (what a
``Segmenter`` returns), or a list of :class:`Detection` when one category has several masks with
different attributes (blue clothes and red clothes).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.errors import PerceptionError
from quadrupedgpt.mapping.instance_map import normalise_category


@dataclass(frozen=True)
class Detection:
    """A category name, an (H, W) bool mask, and text attributes such as ``{"colour": "blue"}``."""

    category: str
    mask: np.ndarray
    attributes: Mapping[str, str] = field(default_factory=dict)


Detections = Mapping[str, np.ndarray] | Sequence[Detection] | None


def as_detections(detections: Detections, image_shape: tuple[int, int],
                  attributes: Mapping[str, Mapping[str, str]] | None = None) -> list[Detection]:
    """Validate and normalise masks: names stripped and lower-cased, masks (H, W) bool; empty ones dropped.

    ``attributes`` (for the dict form) maps a category to its mask's attributes.
    """
    if detections is None:
        return []
    if isinstance(detections, Mapping):
        attrs = {normalise_category(k): dict(v) for k, v in (attributes or {}).items()}
        items = [Detection(k, m, attrs.get(normalise_category(k), {})) for k, m in detections.items()]
    else:
        items = list(detections)
    out: list[Detection] = []
    for d in items:
        if not isinstance(d, Detection):
            raise PerceptionError(f"detections must be a {{category: mask}} dict or a Detection list, "
                                  f"got {d!r}")
        name = normalise_category(d.category)
        mask = np.asarray(d.mask)
        if mask.shape != tuple(image_shape):
            raise PerceptionError(f"mask of {name!r} has shape {mask.shape}, "
                                  f"the depth image {tuple(image_shape)}")
        if mask.dtype != bool:
            if not np.issubdtype(mask.dtype, np.number) or not np.all(np.isfinite(mask)):
                raise PerceptionError(f"mask of {name!r} must be bool (or 0/1 numbers), got {mask.dtype}")
            mask = mask > 0.5
        if mask.any():
            out.append(Detection(name, mask, {str(k): str(v) for k, v in dict(d.attributes).items()}))
    return out
