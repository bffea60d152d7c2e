"""Offline instruction decomposition: a clause parser and a table from verb phrases to skills.

1. Refuse what :func:`~quadrupedgpt.reasoning.screening.screen_instruction` refuses (empty, too long,
   code or shell commands, prompt changes); nothing is ever executed.
2. Split into sentences, reorder "A after B" / "after B, A" / "before B, A", split clauses at commas,
   "then", "after that", "finally", and at "and" when a verb follows.
3. Each clause is a skill (first match in :data:`SKILL_PATTERNS`, earliest in the clause), a
   navigation (has a goal), a navigation modifier ("walk through the grass", "be careful": no goal),
   a negated skill (skipped), or unknown (skipped with a warning).
4. A modifier joins the next navigation (else the previous); "sit next to the sofa" becomes
   navigate_to(sofa) + sit_down; "twice"/"three times" repeat a skill.
5. ``stand_up`` is inserted wherever a skill needs standing (the robot starts standing).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Collection
from dataclasses import dataclass
from typing import Any

from quadrupedgpt.reasoning.models import NavigationTarget, Plan
from quadrupedgpt.reasoning.offline.goals import GOAL, has_navigation, parse_navigation
from quadrupedgpt.reasoning.offline.text import Restorer, normalise_instruction, noun_phrase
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
                       r"speak|bark|wave|crouch|lie|duck|tell|take|have|high|cross|climb|return)\b)")


@dataclass
class _Clause:
    kind: str                 # "skill", "nav", "mod"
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


def _classify(clause: str, restore: Restorer, warnings: list[str]) -> list[_Clause]:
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
        warnings.append(f"skipped the negated clause {clause!r}")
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
        if rest and not loc and name != "speaking":
            warnings.append(f"ignored {restore(rest.group(1))!r} after {name}: no skill matches it")
        return out + [_Clause("skill", clause, call)] * min(count, 5)
    if has_navigation(clause):
        return [_Clause("nav" if parse_navigation(clause).goal else "mod", clause)]
    warnings.append(f"no skill matches {clause[:80]!r}; skipped")
    return []


def _nav_call(text: str, target: NavigationTarget, restore: Restorer) -> SkillCall:
    return validate_call("navigate_to", {
        "instruction": ", ".join(restore(t) for t in text.split(" , ")), "goal": target.goal.model_dump() if target.goal else None,
        "through": target.through, "avoid": target.avoid, "cautious": target.cautious})


def _merge(items: list[_Clause], restore: Restorer, warnings: list[str]) -> list[SkillCall]:
    calls: list[SkillCall] = []
    pending: list[str] = []
    last_nav: tuple[int, str] | None = None  # (index in calls, its text)
    for item in items + [_Clause("end", "")]:
        if item.kind == "mod":
            pending.append(item.text)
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
                else:
                    warnings.append(f"{text!r} names no place to go; skipped")
            pending = []
        if item.call is not None:
            calls.append(item.call)
    return calls


def decompose(instruction: str, allowed: Collection[str]) -> Plan:
    """The offline plan for ``instruction`` using only the ``allowed`` skill names."""
    refusal = screen_instruction(instruction)
    if refusal:
        return Plan(refusal=refusal)
    warnings: list[str] = []
    restore = Restorer(instruction)
    items = [c for clause in _clauses(normalise_instruction(instruction))
             for c in _classify(clause, restore, warnings)]
    calls = _merge(items, restore, warnings)
    dropped = sorted({c.name for c in calls} - set(allowed))
    if dropped:
        warnings.append(f"skills not allowed here were dropped: {dropped}")
        calls = [c for c in calls if c.name in allowed]
    if "stand_up" in allowed:
        calls = repair_preconditions(calls)
    if not calls:
        return Plan(refusal="no part of the instruction matches a known skill: "
                            + ", ".join(sorted(allowed)), warnings=warnings)
    return Plan(skills=calls, warnings=warnings)
