"""Output files: checked before any work starts, written under a temporary name and moved into place.

Every command checks the paths it will write *up front* (:func:`check_output_file`,
:func:`check_output_dir`), so an unwritable path is a one-line :class:`~quadrupedgpt.errors.ConfigError`
before the robot moves or a search starts, not a traceback at the end. Files are written with
:func:`write_text_atomic` (or :func:`atomic_path` for writers that want a path): a crash or Ctrl-C never
leaves a half-written file under the final name.
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from quadrupedgpt.errors import ConfigError


def _why(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def check_output_dir(path: str | os.PathLike[str], what: str = "--out-dir") -> Path:
    """``path`` as a folder this process can write files in (created if missing); ConfigError else."""
    text = os.fspath(path)
    if not str(text).strip():
        raise ConfigError(f"{what} is empty; give a folder")
    folder = Path(text)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".write-check.", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ConfigError(f"{what} {str(folder)!r} cannot be written: {_why(exc)}") from None
    return folder


def check_output_file(path: str | os.PathLike[str], what: str, suffix: str | None = None) -> Path:
    """``path`` as a file this process can create or replace (its folder created if missing)."""
    text = os.fspath(path)
    if not str(text).strip():
        raise ConfigError(f"{what} is empty; give a file name")
    file = Path(text)
    if suffix is not None and file.suffix.lower() != suffix:
        raise ConfigError(f"{what} must end in {suffix}, got {str(file)!r}")
    if file.is_dir():
        raise ConfigError(f"{what} {str(file)!r} is a folder; give a file name")
    check_output_dir(file.parent, f"the folder of {what}")
    return file


def check_count(value: object, what: str, low: int = 1, high: int | None = None) -> int:
    """``value`` as a whole number in [low, high]; ConfigError naming ``what`` otherwise."""
    if isinstance(value, bool) or not isinstance(value, int) or value < low or (high is not None and value > high):
        bound = f"in {low}..{high}" if high is not None else f">= {low}"
        raise ConfigError(f"{what} must be a whole number {bound}, got {value!r}")
    return value


def check_number(value: object, what: str, low: float | None = None, high: float | None = None,
                 low_open: bool = False) -> float:
    """``value`` as a finite float in [low, high] (``low_open``: ``low`` excluded)."""
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok and low is not None:
        ok = value > low if low_open else value >= low
    if ok and high is not None:
        ok = value <= high
    if not ok:
        lo = "" if low is None else (f"> {low:g}" if low_open else f">= {low:g}")
        hi = "" if high is None else f"<= {high:g}"
        bound = " and ".join(b for b in (lo, hi) if b)
        raise ConfigError(f"{what} must be a finite number{' ' + bound if bound else ''}, got {value!r}")
    return float(value)


def check_seed(value: object, what: str = "--seed") -> int:
    """A seed for numpy's generators: a whole number in 0 .. 2**32 - 1."""
    return check_count(value, what, 0, 2 ** 32 - 1)


def check_text(value: object, what: str, max_chars: int = 2000) -> str:
    """Text a person typed: non-blank, valid UTF-8 (no undecodable bytes), at most ``max_chars``."""
    if not isinstance(value, str) or not value.strip():
        raise ConfigError(f"{what} is empty; describe it in words")
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        raise ConfigError(f"{what} is not valid UTF-8 text (undecodable bytes); retype it") from None
    if len(value) > max_chars:
        raise ConfigError(f"{what} is {len(value)} characters long; at most {max_chars}")
    return value


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """A temporary path beside ``path``, renamed to ``path`` when the block succeeds, removed if not."""
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{final.stem}.", suffix=f".partial{final.suffix}", dir=final.parent)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)            # as open() would create it, not mkstemp's 0600
    try:
        yield Path(tmp)
        os.replace(tmp, final)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_text_atomic(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` through a temporary file; returns ``path``."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)
