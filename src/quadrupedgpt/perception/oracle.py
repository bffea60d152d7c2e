"""The simulation oracle segmenter: exact masks from the renderer's per-pixel instance ids.

A label text is parsed into a category and attribute words (:mod:`quadrupedgpt.perception.queries`);
its mask is the union of the pixels of every visible instance of that category whose attributes carry
the attribute words ("blue clothes" -> the clothes whose colour is blue). A text that names no known
category gives an empty mask (logged once), or a :class:`PerceptionError` with ``strict=True``.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

import numpy as np

from quadrupedgpt.errors import PerceptionError
from quadrupedgpt.perception.frame import RGBDFrame
from quadrupedgpt.perception.queries import matches, parse_query
from quadrupedgpt.perception.segmenter import check_names
from quadrupedgpt.world.spec import CATEGORIES

log = logging.getLogger(__name__)


class OracleSegmenter:
    """Reads ``frame.seg_ids`` and ``frame.labels`` (frames from :class:`perception.camera.Camera`
    with a label table)."""

    def __init__(self, strict: bool = False):
        self.strict = strict
        self._warned: set[str] = set()

    def _seg(self, frame: RGBDFrame) -> np.ndarray:
        if frame.seg_ids is None:
            raise PerceptionError("the oracle segmenter needs a simulated frame with seg_ids and labels "
                                  "(render with Camera(model, world.label_table(model)))")
        seg = np.asarray(frame.seg_ids)
        if seg.shape != np.asarray(frame.rgb).shape[:2]:
            raise PerceptionError(f"seg_ids shape {seg.shape} differs from the image's {frame.rgb.shape[:2]}")
        return seg

    def resolve(self, frame: RGBDFrame, name: str) -> list[int]:
        """The uids of the visible instances that answer label text ``name``."""
        q = parse_query(name)
        if q.category is None:
            if self.strict:
                raise PerceptionError(f"label {name!r} names no known category; known: {', '.join(CATEGORIES)}")
            if name not in self._warned:
                self._warned.add(name)
                log.warning("label %r names no known category; its mask stays empty", name)
            return []
        values = [v for (_, _, attrs) in frame.labels.values() for v in attrs.values()]
        return sorted(uid for uid, (cat, _, attrs) in frame.labels.items()
                      if matches(q, cat, attrs, values))

    def segment_instances(self, frame: RGBDFrame, names: Sequence[str]) -> dict[str, dict[int, np.ndarray]]:
        """``{name: {uid: mask}}``: one mask per visible instance that answers each name."""
        seg = self._seg(frame)
        return {n: {u: seg == u for u in self.resolve(frame, n)} for n in check_names(names)}

    def segment(self, frame: RGBDFrame, names: Sequence[str]) -> dict[str, np.ndarray]:
        """``{name: mask}``: the union of the instance masks of each name."""
        seg = self._seg(frame)
        return {n: np.isin(seg, self.resolve(frame, n)) for n in check_names(names)}
