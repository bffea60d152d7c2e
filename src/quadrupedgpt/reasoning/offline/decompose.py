"""Offline instruction decomposition: a clause parser and a table from verb phrases to skills.

1. Refuse what :func:`~quadrupedgpt.reasoning.screening.screen_instruction` refuses (empty, too long,
   code or shell commands, prompt changes); nothing is ever executed.
2. Split into sentences, reorder "A after B" / "after B, A" / "before B, A", split clauses at commas,
   "then", "after that", "finally", and at "and" when a verb (or "to") follows.
3. Each clause is a skill (first match in :data:`SKILL_PATTERNS`, earliest in the clause), a
   navigation (has a goal), a navigation modifier ("walk through the grass", "be careful": no goal),
   a further goal right after a navigation ("then the table", "to the sofa", "and the red ball"),
   a reference to the goal before ("the one nearest the bed", "the second one"), filler ("please",
   "thank you": dropped), a negated skill (skipped with a warning), or not understood.
4. One navigation clause naming several goals ("go to the chair and the table") gives one
   navigate_to per goal, in order; words before the goals go with the first, words after with the
   last. "the red and blue ball" is one goal, "the red and blue balls" two.
5. A modifier joins the next navigation (else the previous); "sit next to the sofa" becomes
   navigate_to(sofa) + sit_down; "twice"/"three times" repeat a skill.
6. A plan is honest: any clause not understood (or a skill not allowed here) makes the whole plan a
   refusal that quotes it and says what the robot can do; nothing runs half an instruction.
7. ``stand_up`` is inserted wherever a skill needs standing (the robot starts standing).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Collection
from dataclasses import dataclass
from typing import Any

from quadrupedgpt.reasoning.models import NavigationTarget, Plan
from quadrupedgpt.reasoning.offline.goals import BARE_GOAL, GOAL, goal_span, has_navigation, parse_navigation
from quadrupedgpt.reasoning.offline.lexicon import COLORS, ORDINALS, canonical, surface_forms
from quadrupedgpt.reasoning.offline.text import (
    DETERMINERS,
    VERB_START,
    Restorer,
    normalise_instruction,
    noun_phrase,
    phrase_until_boundary,
    reference,
)
from quadrupedgpt.reasoning.screening import screen_instruction
from quadrupedgpt.skills.registry import SkillCall, repair_preconditions, validate_call

_SAY = re.compile(r"\b(?:say|speak|tell me|announce)\b\s*(.*)$")


def _speak_text(raw: str) -> str:
    m = _SAY.search(raw)
    text = m.group(1).strip(" ,.:'\"") if m else ""
    text = re.sub(r"^(?:that|out loud|aloud|the words?)\s+", "", text)
    return (text[:1].upper() + text[1:]) if text else "Woof!"


SKILL_PATTERNS: list[tuple[re.Pattern[str], str, Callable[[str], dict[str, Any]]]] = [
    (re.compile(r"\b(?:lift|raise|give|show|hold up|put up)\s+(?:up\s+)?(?:me\s+)?(?:your\s+|a\s+|the\s+|"
                r"one\s+)?(?:front\s+|left\s+|right\s+)?(?:paw|leg|foot)\b|\bshake\s+(?:my\s+)?hands?\b|"
                r"\bhigh[\s-]?five\b|\bpaw\b"), "lift_up_paw", lambda raw: {}),
    (re.compile(r"\b(?:greet|wave|welcome|say (?:hi|hello|hey) to)\b"), "greet", lambda raw: {}),
    (re.compile(r"\b(?:shake|wiggle|shiver)\b"), "shake_body", lambda raw: {}),
    (re.compile(r"\bbark\b"), "speaking", lambda raw: {"text": "Woof!"}),
    (re.compile(r"\b(?:say|speak|tell me|announce)\b"), "speaking", lambda raw: {"text": _speak_text(raw)}),
    (re.compile(r"\b(?:sit|take a seat|have a seat)\b"), "sit_down", lambda raw: {}),
    (re.compile(r"\b(?:stand|get up|rise)\b"), "stand_up", lambda raw: {}),
    (re.compile(r"\b(?:squat|crouch|lie|get down|duck|lower (?:yourself|your body))\b"), "squat_down",
     lambda raw: {}),
]
_LOCATIVE = re.compile(r"\b(?:next to|beside|near|by|in front of|on top of|on|onto|at|behind|close to)\s+(.+)$")
_NUM_ORDINAL = re.compile(r"\d{1,2}(?:st|nd|rd|th)")
_REPEAT = re.compile(r"\b(twice|thrice|two times|three times|four times|five times|(\d) times)\b")
_COUNTS = {"twice": 2, "thrice": 3, "two times": 2, "three times": 3, "four times": 4, "five times": 5}
_TRAILING = re.compile(r"\b(?:and|or)\s+((?:and\s+|or\s+)*\w.*)$")   # "sit down and reboot": not a skill
_NEGATED = re.compile(r"^(?:do not|never|not|no|stop)\b")
_LEAD = re.compile(r"^(?:(?:and|then|also|first|firstly|finally|next|lastly|please|now|after that|"
                   r"afterwards|and then|ok|okay|just|to|hey|robot|buddy|can you|could you|would you|"
                   r"i want you to|i would like you to|i'd like you to|go ahead and|kindly)\b\s*)+")
_SPLIT = re.compile(r"\s*(?:,|;|&&?|\|\||\band then\b|\bthen\b|\bafter that\b|\bafterwards\b|\bfinally\b|"
                    r"\bfollowed by\b|\blastly\b)\s*")
_AND_VERB = re.compile(r"\s+(?:and|or)\s+(?=(?:find|go|walk|run|move|head|come|get|navigate|reach|"
                       r"approach|locate|look|search|sit|stand|squat|greet|shake|lift|raise|give|say|"
                       r"speak|bark|wave|crouch|lie|duck|tell|take|have|high|cross|climb|return|"
                       r"to|towards|toward|onto)\b)")
#: words that ask for nothing: a clause of only these is dropped, and they are dropped at a clause's end
_FILLER = re.compile(r"^(?:please|pls|plz|thank you(?: very much)?|thanks(?: a lot)?|ok|okay|alright|"
                     r"all right|good (?:boy|girl|dog)|well done|nice|great|cheers|hey|hi|hello|buddy|"
                     r"robot|now|sure|yes|if you can|if possible|for me|that is all|that's all|go ahead)$")
#: a remark that asks for nothing ("it is a lovely day", "the sofa is blue", "i think ..."): dropped
#: with a warning when it has no skill or navigation phrase
_REMARK = re.compile(r"^(?:it|this|that|there|here|i|you|we|they|he|she|(?:the|a|an|my|your|our) [\w' ]{1,40}?)"
                     r"\s+(?:is|are|was|were|am|'s|'re|looks?|seems?|think|believe|guess|feel|hope|love|like)\b")
_TRAIL_FILLER = re.compile(r"(?:\s+(?:please|pls|for me|now|right now|thanks|thank you|if you can|"
                           r"if possible|ok|okay))+$")


@dataclass
class _Clause:
    kind: str                 # "skill", "nav", "mod", "ref" (the one nearest ..., the second one)
    text: str
    call: SkillCall | None = None


def _reorder(sentence: str) -> list[str]:
    s = sentence.strip()
    for pat, swap in ((r"^(?:after|once|when) (?:you )?(?:have )?(.+?) , (.+)$", False),
                      (r"^before (?:you )?(.+?) , (.+)$", True),
                      (r"^(.+?) after (?!that\b)(?:you )?(?:have )?(.+)$", True),
                      (r"^(.+?) before (?:you )?(.+)$", False)):
        m = re.match(pat, s)
        if m:
            a, b = m.group(1), m.group(2)
            return [b, a] if swap else [a, b]
    return [s]


def _clauses(text: str) -> list[str]:
    out = []
    for sentence in re.split(r"\s*[.!?]\s*", text):
        for part in _reorder(sentence):
            for piece in _SPLIT.split(part):
                out += [c for c in _AND_VERB.split(piece) if c.strip()]
    return [_LEAD.sub("", c).strip() for c in out if _LEAD.sub("", c).strip()]


def _plural(word: str) -> bool:
    """``balls`` yes, ``clothes``/``glass``/``grass`` no (their own canonical names)."""
    return word.endswith("s") and not word.endswith("ss") and canonical(word) != word


def _looks_like_goal(phrase: str) -> bool:
    """``the table``, ``a red ball``, ``second chair``, or a bare known category (``sofa``); not
    ``jump`` or ``open the door`` (a verb phrase that merely ends in a category)."""
    words = phrase.split()
    if not words or VERB_START.match(phrase) or noun_phrase(phrase) is None:
        return False
    first = words[0]
    return first in DETERMINERS or first in COLORS or first in ORDINALS or _NUM_ORDINAL.fullmatch(first) \
        is not None or any(f in surface_forms() for f in (phrase, phrase[:-1], phrase[:-2]))


def _goal_phrases(phrase: str) -> tuple[list[str], str]:
    """The goals of one goal phrase and what follows them that is no goal: ``the chair and the
    table`` -> both; ``the red and blue ball`` -> itself (one ball); ``the red and blue balls`` ->
    ``the red balls``, ``the blue balls``; ``the table and jump`` -> ``the table`` and ``jump``."""
    parts = re.split(r"\s+and\s+", phrase.strip())
    if len(parts) == 1:
        return parts, ""
    modifiers = DETERMINERS | set(COLORS)
    if all(all(w in modifiers for w in p.split()) for p in parts[:-1]):        # a colour list
        last = parts[-1].split()
        head = [w for w in last if w not in modifiers]
        if not head or not _plural(head[-1]):
            return [phrase], ""
        colours = [[w for w in p.split() if w in COLORS] for p in parts[:-1]]
        colours.append([w for w in last if w in COLORS])
        return ["the " + " ".join(c + head) for c in colours], ""
    goals = parts[:1]
    for k, part in enumerate(parts[1:], 1):
        if not _looks_like_goal(part):
            return goals, " and ".join(parts[k:])
        goals.append(part)
    return goals, ""


def _navigation(text: str, uncovered: list[str], restore: Restorer) -> list[_Clause]:
    """A clause with a navigation phrase: one "nav" per goal it names (or one "mod" without a goal);
    words after the goals that are no goal ("and jump") go to ``uncovered``."""
    if parse_navigation(text).goal is None:
        return [_Clause("mod", text)]
    span = goal_span(text)
    goals, rest = _goal_phrases(text[span[0]:span[1]]) if span else ([], "")
    if rest:
        uncovered.append(restore(rest))
    if len(goals) <= 1 and not rest:
        return [_Clause("nav", text)]
    assert span is not None
    if len(goals) == 1:
        return [_Clause("nav", (text[:span[0]] + goals[0] + text[span[1]:]).rstrip())]
    first = (text[:span[0]] + goals[0]).strip()
    last = ("go to " + goals[-1] + text[span[1]:]).rstrip()
    return [_Clause("nav", first)] + [_Clause("nav", "go to " + g) for g in goals[1:-1]] + [_Clause("nav", last)]


def _further_goal(clause: str, before: list[_Clause]) -> bool:
    """``the table``, ``the red ball without stepping on the grass`` right after a navigation; a
    bare word only when it is a known category ("then sofa"), so that "then dance" is no place."""
    if not before or before[-1].kind not in ("nav", "mod", "ref"):
        return False
    phrase, _ = phrase_until_boundary(clause, 0)
    return _looks_like_goal(phrase)


def _classify(clause: str, before: list[_Clause], restore: Restorer, warnings: list[str],
              uncovered: list[str]) -> list[_Clause]:
    clause = _TRAIL_FILLER.sub("", clause).strip()
    if not clause or _FILLER.match(clause):
        return []
    count = 1
    m = _REPEAT.search(clause)
    if m:
        count = int(m.group(2)) if m.group(2) else _COUNTS[m.group(1)]
        clause = (clause[:m.start()] + clause[m.end():]).strip()
    hits = [(mm.start(), i) for i, (p, _, _) in enumerate(SKILL_PATTERNS) if (mm := p.search(clause))]
    nav = GOAL.search(clause)
    if _NEGATED.match(clause):
        if has_navigation(clause) and parse_navigation(clause).avoid:
            return [_Clause("mod", clause)]
        warnings.append(f"skipped the negated clause {restore(clause)!r}: nothing to do")
        return []
    if hits and (nav is None or min(hits)[0] < nav.start()):
        _, i = min(hits)
        _, name, make_args = SKILL_PATTERNS[i]
        out: list[_Clause] = []
        loc = _LOCATIVE.search(clause) if name in ("sit_down", "squat_down") else None
        if loc and noun_phrase(loc.group(1)) is not None:
            out.append(_Clause("nav", f"go to {loc.group(1)}"))
        call = validate_call(name, make_args(restore(clause)))
        rest = _TRAILING.search(clause, SKILL_PATTERNS[i][0].search(clause).end())
        words = re.sub(r"^(?:(?:and|or)\s+)+", "", rest.group(1)) if rest else ""
        if words and not loc and name != "speaking" and not _FILLER.match(words):
            uncovered.append(restore(words))
        return out + [_Clause("skill", clause, call)] * min(count, 5)
    if reference(clause) is not None:
        return [_Clause("ref", clause)]
    if _further_goal(clause, before):
        return _navigation("go to " + clause, uncovered, restore)
    if has_navigation(clause):
        return _navigation(clause, uncovered, restore)
    if _REMARK.match(clause):
        warnings.append(f"ignored the remark {restore(clause)[:80]!r}: it asks for nothing")
        return []
    uncovered.append(restore(clause)[:80])
    return []


def _restore(piece: str, restore: Restorer) -> str:
    """The user's words for ``piece``; a ``go to`` the decomposer put before a further goal stays."""
    words = restore(piece)
    if words == piece and piece.startswith("go to "):
        return "go to " + restore(piece[len("go to "):])
    return words


def _nav_call(text: str, target: NavigationTarget, restore: Restorer) -> SkillCall:
    return validate_call("navigate_to", {
        "instruction": ", ".join(_restore(t, restore) for t in text.split(" , ")), "goal": target.goal.model_dump() if target.goal else None,
        "through": target.through, "avoid": target.avoid, "cautious": target.cautious})


def _merge(items: list[_Clause], restore: Restorer, warnings: list[str],
           uncovered: list[str]) -> list[SkillCall]:
    calls: list[SkillCall] = []
    pending: list[str] = []
    last_nav: tuple[int, str] | None = None  # (index in calls, its text)
    for item in items + [_Clause("end", "")]:
        if item.kind == "mod":
            pending.append(item.text)
            continue
        if item.kind == "ref":
            if last_nav is None or last_nav[0] != len(calls) - 1:
                uncovered.append(restore(item.text))
                continue
            text = " , ".join([last_nav[1]] + pending + [item.text])
            pending = []
            calls[-1] = _nav_call(text, parse_navigation(text), restore)
            last_nav = (len(calls) - 1, text)
            continue
        if item.kind == "nav":
            text = " , ".join(pending + [item.text])
            pending = []
            calls.append(_nav_call(text, parse_navigation(text), restore))
            last_nav = (len(calls) - 1, text)
            continue
        if pending:
            if last_nav is not None and last_nav[0] == len(calls) - 1:
                text = " , ".join([last_nav[1]] + pending)
                calls[-1] = _nav_call(text, parse_navigation(text), restore)
            else:
                text = " , ".join(pending)
                target = parse_navigation(text)
                if target.through:
                    goal = noun_phrase(target.through[-1])
                    calls.append(_nav_call(text, target.model_copy(update={"goal": goal}), restore))
                elif GOAL.search(text) or BARE_GOAL.search(text):     # "go to the one by the bed"
                    uncovered.append(restore(text) + " (which object?)")
                else:
                    warnings.append(f"{text!r} names no place to go; skipped")
            pending = []
        if item.call is not None:
            calls.append(item.call)
    return calls


def _refusal(parts: list[str], allowed: Collection[str]) -> str:
    """What a refused plan says: the parts it cannot do, and what the robot can."""
    quoted = "; ".join(repr(p) for p in parts[:3]) + ("; ..." if len(parts) > 3 else "")
    can = [n for n in sorted(allowed) if n != "navigate_to"]
    nav = "go to / find <object> (e.g. 'go to the second red chair, then the table')" \
        if "navigate_to" in allowed else ""
    return (f"cannot do {quoted}: not understood as a robot action, so nothing is done. The robot can "
            + ", ".join([x for x in [nav] if x] + can))


def decompose(instruction: str, allowed: Collection[str]) -> Plan:
    """The offline plan for ``instruction`` using only the ``allowed`` skill names; a refusal when
    a part of it is not understood or needs a skill not allowed here."""
    refusal = screen_instruction(instruction)
    if refusal:
        return Plan(refusal=refusal)
    warnings: list[str] = []
    uncovered: list[str] = []
    restore = Restorer(instruction)
    items: list[_Clause] = []
    for clause in _clauses(normalise_instruction(instruction)):
        items += _classify(clause, items, restore, warnings, uncovered)
    calls = _merge(items, restore, warnings, uncovered)
    dropped = sorted({c.name for c in calls} - set(allowed))
    if dropped:
        uncovered += [f"{n} (not available here)" for n in dropped]
    if uncovered:
        return Plan(refusal=_refusal(uncovered, allowed), warnings=warnings)
    if "stand_up" in allowed:
        calls = repair_preconditions(calls)
    if not calls:
        return Plan(refusal="no part of the instruction matches a known skill: "
                            + ", ".join(sorted(allowed)), warnings=warnings)
    return Plan(skills=calls, warnings=warnings)
