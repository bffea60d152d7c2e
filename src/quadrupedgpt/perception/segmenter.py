"""The ``Segmenter`` protocol (a frame and label texts -> one boolean mask per text), its registry, and
helpers shared by the backends.

Backends: ``oracle`` (simulation: the renderer's segmentation and the world's labels) and ``clipseg``
(CLIPSeg through ``transformers``, weights from a local folder). Choose one by name with
:func:`make_segmenter`; the registry :data:`SEGMENTERS` maps a name to a factory that imports its
backend only when called.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np
from scipy import ndimage

from quadrupedgpt.errors import ConfigError, PerceptionError
from quadrupedgpt.perception.frame import RGBDFrame


@runtime_checkable
class Segmenter(Protocol):
    """Open-vocabulary segmentation: ``segment(frame, names)`` returns ``{name: mask}`` with one
    (H, W) boolean mask per distinct name (all False when the name is not seen)."""

    def segment(self, frame: RGBDFrame, names: Sequence[str]) -> dict[str, np.ndarray]: ...


def check_names(names: Sequence[str]) -> list[str]:
    """The distinct label texts in order; :class:`PerceptionError` for a bare string or empty text."""
    if isinstance(names, str):
        raise PerceptionError(f"names must be a sequence of label texts, not one string ({names!r})")
    out: list[str] = []
    for n in names:
        if not isinstance(n, str) or not n.strip():
            raise PerceptionError(f"every label must be a non-empty string, got {n!r}")
        if n not in out:
            out.append(n)
    return out


def check_rgb(frame: RGBDFrame) -> np.ndarray:
    """The frame's RGB image as (H, W, 3) uint8; :class:`PerceptionError` for anything else."""
    rgb = np.asarray(frame.rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.size == 0:
        raise PerceptionError(f"rgb must be an (H, W, 3) image, got shape {rgb.shape}")
    if rgb.dtype != np.uint8:
        raise PerceptionError(f"rgb must be uint8, got {rgb.dtype}")
    return rgb


def split_instances(mask: np.ndarray, min_pixels: int = 1) -> list[np.ndarray]:
    """Split a boolean mask into its 8-connected components of at least ``min_pixels`` pixels
    (largest first): instance masks for a segmenter that gives only one mask per label."""
    labels, n = ndimage.label(np.asarray(mask, bool), structure=np.ones((3, 3), bool))
    if n == 0:
        return []
    sizes = np.bincount(labels.ravel())[1:]
    order = [i + 1 for i in np.argsort(-sizes, kind="stable") if sizes[i] >= min_pixels]
    return [labels == k for k in order]


def _oracle(**kwargs: Any) -> Segmenter:
    from quadrupedgpt.perception.oracle import OracleSegmenter
    return OracleSegmenter(**kwargs)


def _clipseg(**kwargs: Any) -> Segmenter:
    from quadrupedgpt.perception.clipseg import ClipSegSegmenter
    return ClipSegSegmenter(**kwargs)


SEGMENTERS: Mapping[str, Callable[..., Segmenter]] = {"oracle": _oracle, "clipseg": _clipseg}


def make_segmenter(name: str, **kwargs: Any) -> Segmenter:
    """The segmenter registered as ``name`` built with ``kwargs`` (see each backend's constructor)."""
    if name not in SEGMENTERS:
        raise ConfigError(f"unknown segmenter {name!r}; known: {', '.join(SEGMENTERS)}")
    return SEGMENTERS[name](**kwargs)
