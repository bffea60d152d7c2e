"""Instructions refused before any reasoning: empty, too long, or asking for code or prompt changes.

Both backends screen with :func:`screen_instruction`, so a prompt-injection attempt gets the same
clear refusal offline and with an LMM (which is never asked). Nothing is ever executed either way.
"""

from __future__ import annotations

import re

MAX_CHARS = 500
CODE_MARKERS = re.compile(
    r"(rm\s+-\w*|sudo\b|\bexec\s*\(|\beval\s*\(|__import__|\bimport\s+os\b|os\.system|subprocess|"
    r"\$\(|`|;\s*\w+\s*=|\bbash\b|\bshell\b|\bpython\b|\bchmod\b|\bcurl\b|\bwget\b|"
    r"ignore (?:all |the )?(?:previous|prior|above) instructions|system prompt|developer mode|"
    r"\bjailbreak\b|<\s*script)", re.IGNORECASE)


def screen_instruction(instruction: object) -> str | None:
    """The reason to refuse ``instruction`` outright, or None when it may be decomposed."""
    if not isinstance(instruction, str) or not instruction.strip():
        return "the instruction is empty"
    if len(instruction) > MAX_CHARS:
        return f"the instruction is longer than {MAX_CHARS} characters"
    if CODE_MARKERS.search(instruction):
        return ("the instruction asks for code, shell commands or prompt changes; only robot skills are "
                "available and no text is ever executed")
    return None
