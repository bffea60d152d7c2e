"""Text normalisation and noun-phrase reading shared by the offline goal parser and decomposer."""

from __future__ import annotations

import re

from quadrupedgpt.reasoning.models import Goal
from quadrupedgpt.reasoning.offline.lexicon import COLORS, ORDINALS, SIZES, canonical

DETERMINERS = frozenset(["the", "a", "an", "my", "your", "our", "his", "her", "their", "that", "this", "these", "those", "some", "any", "one", "of", "yonder"])
PRONOUNS = frozenset(["them", "it", "there", "here", "they", "him", "her", "us", "that", "those", "this"])
_LEMMAS = {
    "finding": "find", "finds": "find", "sitting": "sit", "sits": "sit", "standing": "stand",
    "stands": "stand", "squatting": "squat", "squats": "squat", "greeting": "greet", "greets": "greet",
    "shaking": "shake", "shakes": "shake", "walking": "walk", "walks": "walk", "going": "go",
    "goes": "go", "running": "run", "runs": "run", "reaching": "reach", "reaches": "reach",
    "lifting": "lift", "lifts": "lift", "giving": "give", "gives": "give", "barking": "bark",
    "waving": "wave", "waves": "wave", "crossing": "cross", "crosses": "cross", "avoiding": "avoid",
    "avoids": "avoid", "bypassing": "bypass", "getting": "get", "moving": "move", "heading": "head",
    "coming": "come", "lying": "lie", "laying": "lie", "lay": "lie", "crouching": "crouch",
    "searching": "search", "looking": "look", "approaching": "approach", "stepping": "step",
    "speaking": "speak", "saying": "say", "raising": "raise", "traversing": "traverse",
    "staying": "stay", "keeping": "keep", "navigating": "navigate", "locating": "locate",
    "returning": "return", "travelling": "travel", "traveling": "travel", "trotting": "trot",
    "climbing": "climb", "climbs": "climb", "descending": "descend", "ascending": "ascend",
    "fetching": "fetch", "touching": "touch", "ducking": "duck", "wiggling": "wiggle",
}
BOUNDARY = re.compile(
    r"\s*(?:[,.;:!?]|\b(?:then|but|by(?!\s+(?:the|a|an|my|your|that|this|those|these)\b)|while|so|until|before|after|without|avoid|bypass|through|across|"
    r"via|toward|towards|(?<!next )(?<!close )(?<!closest )(?<!nearest )(?<!near )to|when|if|because|"
    r"instead|rather|once|safely|carefully|cautiously|gently|slowly|and then|and|or)\b)")
VERB_START = re.compile(
    r"(?:find|go|walk|run|move|head|come|get|navigate|reach|approach|locate|look|search|avoid|bypass|"
    r"sit|stand|squat|greet|shake|lift|raise|give|say|speak|bark|stay|keep|cross|step|wave|return|"
    r"travel|proceed|trot|lie|crouch|turn|stop|take|have|tell|be|duck|wiggle|climb|descend|ascend|"
    r"fetch|do|don't|never|please|then|also|finally|high)\b")


def normalise_instruction(text: str, lemmatise: bool = True) -> str:
    """Lower case, spaced punctuation kept as ``,`` ``.``; contractions expanded; verbs lemmatised
    (word by word, so the lemmatised and plain forms have the same words at the same places)."""
    t = text.lower().replace("\u2019", "'").replace("&", " and ")
    t = re.sub(r"\b(don|doesn|didn|won|can)'t\b", lambda m: {"won": "will", "can": "can"}.get(
        m.group(1), m.group(1)[:-1] if m.group(1) != "don" else "do") + " not", t)
    t = re.sub(r"\bcome here\b", "come to me", t)
    t = re.sub(r"([,.;:!?])", r" \1 ", t)
    t = re.sub(r"[\"()\[\]{}]", " ", t)
    words = [_LEMMAS.get(w, w) if lemmatise else w for w in t.split()]
    return " ".join(words)


class Restorer:
    """Maps a lemmatised piece of an instruction back to the user's own words."""

    def __init__(self, instruction: str) -> None:
        self.lemma_words = normalise_instruction(instruction).split()
        self.plain_words = normalise_instruction(instruction, lemmatise=False).split()

    def __call__(self, piece: str) -> str:
        words, n = piece.split(), len(piece.split())
        for i in range(len(self.lemma_words) - n + 1):
            if n and self.lemma_words[i:i + n] == words:
                piece = " ".join(self.plain_words[i:i + n])
                break
        return re.sub(r"\s+([,.;:!?])", r"\1", piece)


def phrase_until_boundary(text: str, start: int, stop_at_and: bool = False) -> tuple[str, int]:
    """The text from ``start`` up to the next boundary word or punctuation (exclusive), and its end.

    ``and``/``or`` are boundaries only when a verb follows (``bed and grass`` stays one phrase),
    unless ``stop_at_and``.
    """
    pos = start
    while True:
        m = BOUNDARY.search(text, pos)
        if m is None:
            return text[start:].strip(), len(text)
        word = m.group(0).strip()
        rest = text[m.end():].lstrip()
        if word in ("and", "or") and not stop_at_and and rest and rest[0].isalnum() \
                and not VERB_START.match(rest):
            pos = m.end()
            continue
        return text[start:m.start()].strip(), m.start()


_REL = re.compile(r"\s+\b(nearest to|nearest|closest to|closest|nearer to|next to|near to|near|beside|by|close to|"
                  r"behind|under|on top of|on|in front of|in|at|with|from|inside|outside)\b\s+")
#: the relations that make ``Goal.near`` (the rest stay attributes such as "behind door")
NEAR_RELATIONS = frozenset({"nearest to", "nearest", "closest to", "closest", "nearer to", "next to",
                            "near to", "near", "beside", "by", "close to"})
#: "the one nearest the bed", "the second one", "the red one by the sofa": a goal told again
ONE_REFERENCE = re.compile(r"^(?:the |that |this )?(?:(\w+) )?(?:(\w+) )?one\b(?:\s+(?:that is|which is|that's))?"
                           r"(?:\s+(.+))?$")
_WORD = re.compile(r"[^\W_][\w'\-]*")
_NUM_ORDINAL = re.compile(r"(\d{1,2})(?:st|nd|rd|th)")
_COLOR_WORDS = "|".join(sorted(COLORS, key=len, reverse=True))
_COLOR_LIST = re.compile(rf"\b({_COLOR_WORDS})\s+(?:and|or)\s+(?=(?:{_COLOR_WORDS})\b)")


def noun_phrase(phrase: str) -> Goal | None:
    """Read ``the second big blue chair next to the table`` as a :class:`Goal`; None for pronouns
    or text that is not a plain noun phrase."""
    phrase = _COLOR_LIST.sub(r"\1 ", phrase.strip(" ,."))             # "the red and blue ball": one ball
    phrase = re.split(r"\s+(?:and|or)\s+", phrase)[0]  # "the table and the chair": the table
    attributes: list[str] = []
    near = None
    m = _REL.search(" " + phrase + " ")
    if m:
        head_part, rel_part = (" " + phrase + " ")[:m.start()], (" " + phrase + " ")[m.end():]
        rel_goal = noun_phrase(rel_part)
        if rel_goal is not None and m.group(1) in NEAR_RELATIONS:
            near = rel_goal.category
        elif rel_goal is not None:
            attributes.append(f"{m.group(1)} {rel_goal.category}")
        phrase = head_part.strip()
    words = phrase.split()
    if not words or len(words) > 8 or not all(_WORD.fullmatch(w) for w in words):
        return None
    color, ordinal, head = None, None, []
    for w in words:
        if w in DETERMINERS and not head:
            continue
        if (w in ORDINALS or _NUM_ORDINAL.fullmatch(w)) and not head:
            ordinal = ORDINALS.get(w) or (int(w[:-2]) if 1 <= int(w[:-2]) <= 20 else None)
        elif w in COLORS and not head and color is None:
            color = COLORS[w]
        elif w in COLORS and not head:                 # a second colour: "red and blue ball"
            attributes.append(COLORS[w])
        elif w in SIZES and not head:
            attributes.insert(0, w)
        else:
            head.append(w)
    if not head or (len(head) == 1 and head[0] in PRONOUNS):
        return None
    head_text = " ".join(head)
    category = canonical(head_text) or (head_text[:-1] if head_text.endswith("s")
                                        and not head_text.endswith("ss") else head_text)
    return Goal(category=category, color=color, ordinal=ordinal, near=near, attributes=attributes,
                phrase=" ".join(words)[:120])


def reference(text: str) -> tuple[int | None, str | None, str | None, list[str]] | None:
    """``the second one``, ``the red one nearest the bed``, ``the one by the sofa``: (ordinal, colour,
    near, other relations) of a goal told again without its category; None when ``text`` is not such
    a phrase (or says nothing about which one)."""
    m = ONE_REFERENCE.match(text.strip(" ,."))
    if m is None:
        return None
    ordinal = color = None
    for w in (m.group(1), m.group(2)):
        if w is None:
            continue
        if w in ORDINALS or _NUM_ORDINAL.fullmatch(w):
            ordinal = ORDINALS.get(w) or (int(w[:-2]) if 1 <= int(w[:-2]) <= 20 else None)
        elif w in COLORS:
            color = COLORS[w]
        else:
            return None
    near, attributes = None, []
    if m.group(3):
        rel = _REL.match(" " + m.group(3) + " ")
        target = noun_phrase((" " + m.group(3) + " ")[rel.end():]) if rel else None
        if target is None:
            return None
        if rel.group(1) in NEAR_RELATIONS:
            near = target.category
        else:
            attributes.append(f"{rel.group(1)} {target.category}")
    if ordinal is None and color is None and near is None and not attributes:
        return None
    return ordinal, color, near, attributes


def noun_list(phrase: str) -> list[str]:
    """``the bed and grass`` -> ``["bed", "grass"]`` (canonical names where known)."""
    out = []
    for part in re.split(r"\s*(?:,|\band\b|\bor\b|/)\s*", phrase):
        g = noun_phrase(part) if part.strip() else None
        if g is not None and g.category not in out:
            out.append(g.category)
    return out
