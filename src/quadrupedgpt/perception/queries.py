"""Parse open-vocabulary label text ("the blue clothes", "couches", "a red ball") into a category of the
simulated worlds plus attribute words, for the oracle segmenter.

The head noun is the last word (or two-word phrase) that names a category, directly or through
:data:`SYNONYMS` or a plural ending (-s, -es); the other words are attribute words, which an instance
must carry among its attribute values when they are known attribute values (colours, materials...).
Words the world cannot judge ("big", "old") are ignored.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass
from types import MappingProxyType

from quadrupedgpt.errors import PerceptionError
from quadrupedgpt.world.palette import COLOURS
from quadrupedgpt.world.spec import CATEGORIES

SYNONYMS = MappingProxyType({
    "couch": "sofa", "settee": "sofa", "clothing": "clothes", "cloth": "clothes", "shirt": "clothes",
    "t-shirt": "clothes", "laundry": "clothes", "garment": "clothes", "desk": "table",
    "stair": "stairs", "staircase": "stairs", "steps": "stairs", "step": "stairs", "ramp": "slope",
    "incline": "slope", "lawn": "grass", "turf": "grass", "pebbles": "gravel", "stones": "gravel",
    "mat": "mattress", "carton": "box", "cardboard box": "box", "potted plant": "plant",
    "flower": "plant", "houseplant": "plant", "cupboard": "cabinet", "wardrobe": "cabinet",
    "ground": "floor", "carpet": "floor", "rug": "floor",
})
COLOUR_SYNONYMS = MappingProxyType({"gray": "grey", "navy": "blue", "crimson": "red", "tan": "beige"})
STOPWORDS = frozenset({"the", "a", "an", "some", "any", "of", "pile", "heap", "my", "that", "this", "those",
                       "these", "coloured", "colored"})


@dataclass(frozen=True)
class Query:
    """A parsed label: ``category`` (None when the text names no known category) and the attribute
    words it requires."""

    text: str
    category: str | None
    attributes: tuple[str, ...]


def _singular(word: str) -> str | None:
    for w in (word, word[:-1] if word.endswith("s") else "", word[:-2] if word.endswith("es") else ""):
        if w in CATEGORIES:
            return w
        if w in SYNONYMS:
            return SYNONYMS[w]
    return None


def parse_query(text: str) -> Query:
    """Parse one label text (see the module docstring); :class:`PerceptionError` for empty text."""
    if not isinstance(text, str) or not text.strip():
        raise PerceptionError(f"a segmentation label must be a non-empty string, got {text!r}")
    words = [w for w in re.split(r"[^a-z0-9\-]+", text.lower().replace("_", " ")) if w and w not in STOPWORDS]
    for i in range(len(words) - 1, -1, -1):
        for span in (2, 1):
            if i - span + 1 < 0:
                continue
            phrase = " ".join(words[i - span + 1: i + 1])
            cat = _singular(phrase) if span == 1 else SYNONYMS.get(phrase, phrase if phrase in CATEGORIES else None)
            if cat is not None:
                rest = words[: i - span + 1] + words[i + 1:]
                return Query(text, cat, tuple(COLOUR_SYNONYMS.get(w, w) for w in rest))
    return Query(text, None, tuple(COLOUR_SYNONYMS.get(w, w) for w in words))


def matches(query: Query, category: str, attributes: dict, known_values: Iterable[str] = ()) -> bool:
    """Whether an instance (``category``, ``attributes``) answers ``query``: same category, and every
    attribute word that is a known value (a palette colour or one of ``known_values``) among the
    instance's attribute values."""
    if query.category is None or query.category != category:
        return False
    known = set(COLOURS) | {str(v).lower() for v in known_values}
    values = {str(v).lower() for v in attributes.values()}
    return all(w in values for w in query.attributes if w in known)
