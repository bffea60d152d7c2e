"""``quadrupedgpt bench instructions``: instruction decomposition against a gold set.

Each JSONL line holds an instruction and its gold skill sequence. A predicted call matches a gold
call when the names match and, for navigate_to, the goal category (canonical lexicon names: "lawn"
is grass), colour, ordinal, the through and avoid sets and the caution flag match; for speaking,
the text (case and punctuation ignored). Metrics:

- schema-valid rate: the reasoner returned a plan whose every call passed the skill schema;
- unknown-skill rate: any answer (including rejected attempts) named a skill not in the registry;
- exact match: the whole sequence matches;
- normalised edit distance: Levenshtein distance over calls / max(len(gold), len(predicted));
- executable rate: every call's posture precondition holds in turn (the robot starts standing).

Writes ``benchmarks/instructions_<backend>.md`` (``..._<set name>.md`` for a ``--data`` set).
"""

from __future__ import annotations

import argparse
import json
import re
import shlex
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from quadrupedgpt.errors import ConfigError, ReasonerError
from quadrupedgpt.outputs import check_count, check_output_dir, write_text_atomic
from quadrupedgpt.reasoning.base import Reasoner, make_reasoner
from quadrupedgpt.reasoning.cli_args import add_reasoner_arguments, config_from_args
from quadrupedgpt.reasoning.offline.lexicon import canonical
from quadrupedgpt.reasoning.planner import plan_instruction
from quadrupedgpt.skills.registry import check_preconditions

Token = tuple[Any, ...]


def load_set(path: str | Path | None = None) -> list[dict[str, Any]]:
    """The instruction set (default: the one shipped with the package)."""
    if path is None:
        text = resources.files("quadrupedgpt.reasoning").joinpath("data/instructions.jsonl").read_text()
    else:
        text = Path(path).read_text()
    items = [json.loads(line) for line in text.splitlines() if line.strip()]
    for it in items:
        if not {"id", "instruction", "gold"} <= set(it):
            raise ConfigError(f"instruction set entry {it.get('id')!r} lacks id, instruction or gold")
    return items


def _cat(name: Any) -> Any:
    return (canonical(name) or name.strip().lower()) if isinstance(name, str) else name


def token(call: dict[str, Any]) -> Token:
    """The comparable form of one call (a gold dict or ``SkillCall.to_dict()``)."""
    name, args = call["name"], call.get("args") or {}
    if name == "navigate_to":
        goal = args.get("goal") or {}
        return (name, _cat(goal.get("category")), goal.get("color"), goal.get("ordinal"),
                tuple(sorted(_cat(c) for c in args.get("through") or [])),
                tuple(sorted(_cat(c) for c in args.get("avoid") or [])), bool(args.get("cautious")))
    if name == "speaking":
        return (name, " ".join(re.sub(r"[^a-z0-9 ]", " ", str(args.get("text", "")).lower()).split()))
    return (name,)


def edit_distance(a: Sequence[Token], b: Sequence[Token]) -> int:
    """Levenshtein distance between two call sequences."""
    prev = list(range(len(b) + 1))
    for i, x in enumerate(a, 1):
        cur = [i]
        for j, y in enumerate(b, 1):
            cur.append(min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (x != y)))
        prev = cur
    return prev[-1]


@dataclass
class Outcome:
    id: str
    category: str
    instruction: str
    predicted: list[dict[str, Any]]
    valid: bool
    unknown_skill: bool
    exact: bool
    distance: float
    executable: bool
    note: str
    seconds: float
    attempts: list[dict[str, Any]] = field(default_factory=list)   # the LMM's, one per answer asked for


def evaluate_one(reasoner: Reasoner, item: dict[str, Any]) -> Outcome:
    t0 = time.perf_counter()
    gold = [token(c) for c in item["gold"]]
    try:
        plan = plan_instruction(reasoner, item["instruction"])
        predicted, valid = [c.to_dict() for c in plan.skills], True
        messages = plan.warnings + ([plan.refusal] if plan.refusal else [])
        executable = not check_preconditions(plan.skills)
    except ReasonerError as exc:
        predicted, valid, executable = [], False, False
        messages = [str(exc)] + list(getattr(exc, "attempts", []))
    pred = [token(c) for c in predicted]
    dist = edit_distance(pred, gold) / max(len(pred), len(gold), 1)
    attempts = reasoner.drain_attempts() if hasattr(reasoner, "drain_attempts") else []
    return Outcome(item["id"], item.get("category", ""), item["instruction"], predicted, valid,
                   any("unknown skill" in m for m in messages), pred == gold, dist, executable,
                   "; ".join(messages)[:200], time.perf_counter() - t0, attempts)


def lmm_calls(outcomes: Sequence[Outcome]) -> dict[str, float]:
    """Per LMM call (one HTTP answer): how many there were, how many were schema-valid, the longest;
    per question (a call and its retries): how many got a valid answer, the longest."""
    calls = [a for o in outcomes for a in o.attempts]
    groups: list[list[dict[str, Any]]] = []
    for a in calls:                       # a question's first attempt opens it
        if a.get("attempt") == 1 or not groups:
            groups.append([])
        groups[-1].append(a)
    questions = dict(enumerate(groups))
    n, q = max(len(calls), 1), max(len(questions), 1)
    return {"calls": len(calls), "valid_calls": sum(bool(a.get("ok")) for a in calls) / n,
            "max_call_s": max((a.get("seconds", 0.0) for a in calls), default=0.0),
            "questions": len(questions), "answered": sum(any(a.get("ok") for a in v) for v in questions.values()) / q,
            "max_question_s": max((sum(a.get("seconds", 0.0) for a in v) for v in questions.values()), default=0.0)}


def summarise(outcomes: Sequence[Outcome]) -> dict[str, float]:
    n = max(len(outcomes), 1)
    return {"n": len(outcomes), "schema_valid": sum(o.valid for o in outcomes) / n,
            "unknown_skill": sum(o.unknown_skill for o in outcomes) / n,
            "exact": sum(o.exact for o in outcomes) / n,
            "edit_distance": sum(o.distance for o in outcomes) / n,
            "executable": sum(o.executable for o in outcomes) / n,
            "seconds": sum(o.seconds for o in outcomes) / n}


def _short(calls: list[dict[str, Any]]) -> str:
    out = []
    for c in calls:
        t = token(c)
        out.append(t[0] if len(t) == 1 else f"{t[0]}{[x for x in t[1:] if x not in (None, (), False)]}")
    return ", ".join(out) or "(none)"


def report(outcomes: Sequence[Outcome], backend: str, command: str) -> str:
    """The Markdown report."""
    s = summarise(outcomes)
    lines = [f"# Instruction benchmark: `{backend}` reasoner", "",
             f"Made with `{command}` ({s['n']} instructions).", "",
             "| schema-valid | unknown-skill | exact match | norm. edit distance | executable | s / instr. |",
             "|---|---|---|---|---|---|",
             (f"| {s['schema_valid']:.1%} | {s['unknown_skill']:.1%} | {s['exact']:.1%} | "
              f"{s['edit_distance']:.3f} | {s['executable']:.1%} | {s['seconds']:.4f} |"), "",
             f"Slowest instruction: {max((o.seconds for o in outcomes), default=0.0):.2f} s.", ""]
    c = lmm_calls(outcomes)
    if c["calls"]:
        lines += ["LMM calls (one HTTP answer each; a question is a call and its re-asks):", "",
                  "| calls | schema-valid calls | slowest call | questions | answered validly | slowest question |",
                  "|---|---|---|---|---|---|",
                  (f"| {c['calls']} | {c['valid_calls']:.1%} | {c['max_call_s']:.1f} s | {c['questions']} | "
                   f"{c['answered']:.1%} | {c['max_question_s']:.1f} s |"), ""]
    lines += ["## By category", "", "| category | n | exact | edit distance |", "|---|---|---|---|"]
    for cat in dict.fromkeys(o.category for o in outcomes):
        sub = summarise([o for o in outcomes if o.category == cat])
        lines.append(f"| {cat} | {sub['n']} | {sub['exact']:.1%} | {sub['edit_distance']:.3f} |")
    lines += ["", "The shipped set (`reasoning/data/instructions.jsonl`) was written for this project together",
              "with the offline reasoner's rules, so offline figures on it show coverage of that phrasing, not",
              "generalisation; `benchmarks/data/heldout.jsonl` was written after the rules and not used to",
              "change them. Gold conventions: the robot starts standing, `stand_up` is part of the gold",
              "wherever a skill needs standing, category names are the lexicon's canonical names, refusals",
              "have no skills."]
    misses = [o for o in outcomes if not o.exact]
    lines += ["", "## Mismatches", ""] + (["none"] if not misses else [
        "| id | instruction | predicted | note |", "|---|---|---|---|"] + [
        f"| {o.id} | {o.instruction} | {_short(o.predicted)} | {o.note.replace('|', '/')} |" for o in misses])
    return "\n".join(lines) + "\n"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--data", default=None, help="a JSONL instruction set (default: the shipped one)")
    parser.add_argument("--out-dir", default="out/bench", help="report folder (benchmarks: the checked-in tables)")
    parser.add_argument("--limit", type=int, default=None, help="only the first N instructions")
    add_reasoner_arguments(parser)


def _command(args: argparse.Namespace) -> str:
    parts = ["quadrupedgpt", "bench", "instructions"]
    for flag in ("data", "limit", "reasoner", "llm_base_url", "llm_model", "llm_structured_output",
                 "embeddings"):
        value = getattr(args, flag, None)
        if value is not None:
            parts += ["--" + flag.replace("_", "-"), str(value)]
    return shlex.join(parts)


def run(args: argparse.Namespace) -> int:
    if args.limit is not None:
        check_count(args.limit, "--limit", 1)
    check_output_dir(args.out_dir)
    config = config_from_args(args)
    reasoner = make_reasoner(config)
    items = load_set(args.data)[: args.limit]
    check = getattr(reasoner, "preflight", None)     # an endpoint's cheap check, before the first question
    if check is not None:
        check()
    outcomes = [evaluate_one(reasoner, it) for it in items]
    text = report(outcomes, config.backend, _command(args))
    suffix = f"_{Path(args.data).stem}" if args.data else ""
    out = Path(args.out_dir) / f"instructions_{config.backend}{suffix}.md"
    write_text_atomic(out, text)
    s = summarise(outcomes)
    print(f"{s['n']} instructions: schema-valid {s['schema_valid']:.1%}, unknown-skill {s['unknown_skill']:.1%}, "
          f"exact {s['exact']:.1%}, edit distance {s['edit_distance']:.3f}, executable {s['executable']:.1%}")
    c = lmm_calls(outcomes)
    if c["calls"]:
        print(f"LMM: {c['calls']} calls, {c['valid_calls']:.1%} schema-valid, slowest {c['max_call_s']:.1f} s; "
              f"{c['questions']} questions, {c['answered']:.1%} answered validly, slowest {c['max_question_s']:.1f} s")
    print(f"wrote {out}")
    return 0
