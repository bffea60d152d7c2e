"""The category lexicon: canonical names, synonyms, traversal costs (``data/categories.json``)."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

COLORS: dict[str, str] = {c: c for c in (
    "red", "green", "blue", "yellow", "orange", "purple", "pink", "white", "black", "grey", "brown",
    "beige", "cyan", "gold", "silver")}
COLORS.update({"gray": "grey", "violet": "purple", "navy": "blue", "tan": "beige"})
SIZES = ("big", "small", "large", "little", "tall", "short", "huge", "tiny", "long", "wide", "narrow",
         "round", "square", "soft", "wooden", "striped", "dark", "light", "old", "new")
ORDINALS: dict[str, int] = {"first": 1, "second": 2, "third": 3, "fourth": 4, "fifth": 5, "sixth": 6,
                            "1st": 1, "2nd": 2, "3rd": 3, "4th": 4, "5th": 5, "last": -1}


@dataclass(frozen=True)
class Entry:
    """One canonical category."""

    name: str
    kind: str          # "terrain" or "object"
    cost: float        # in [0, 1], 1 = never traverse
    hard: bool         # physically impassable: an instruction cannot lower the cost
    reason: str
    synonyms: tuple[str, ...]


@lru_cache(maxsize=1)
def entries() -> dict[str, Entry]:
    """All canonical categories by name."""
    text = resources.files("quadrupedgpt.reasoning").joinpath("data/categories.json").read_text()
    raw = json.loads(text)
    out = {}
    for name, d in raw.items():
        if name.startswith("_"):
            continue
        out[name] = Entry(name, d["kind"], float(d["cost"]), bool(d["hard"]), d["reason"],
                          tuple(d["synonyms"]))
    return out


@lru_cache(maxsize=1)
def _surface_forms() -> dict[str, str]:
    forms: dict[str, str] = {}
    for e in entries().values():
        forms[e.name] = e.name
        for s in e.synonyms:
            forms.setdefault(s, e.name)
    return forms


def normalise(text: str) -> str:
    """Lower case, single spaces, no surrounding punctuation."""
    return " ".join(re.sub(r"[^a-z0-9' \-]", " ", text.lower()).split())


def canonical(phrase: str) -> str | None:
    """The canonical category of a phrase (exact synonym, simple plural, or its last words)."""
    words = normalise(phrase).split()
    forms = _surface_forms()
    for start in range(len(words)):  # longest tail first: "coffee table" before "table"
        tail = " ".join(words[start:])
        for cand in (tail, tail[:-1] if tail.endswith("s") else None,
                     tail[:-2] if tail.endswith("es") else None):
            if cand and cand in forms:
                return forms[cand]
    return None


def surface_forms() -> dict[str, str]:
    """Every known word or phrase -> its canonical category."""
    return dict(_surface_forms())
