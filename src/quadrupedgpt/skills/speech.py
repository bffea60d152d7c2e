"""Speech for the ``speaking`` skill: a WAV file from espeak-ng where it is installed, always a record.

:class:`EspeakSpeaker` runs ``espeak-ng -w out.wav --stdin`` (the text goes on stdin, never through a
shell or as a command-line flag). :class:`SilentSpeaker` only records the text, with a duration
estimated at 2.5 words per second. :func:`default_speaker` picks espeak-ng when it is on ``PATH``.
"""

from __future__ import annotations

import hashlib
import logging
import shutil
import subprocess
import wave
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol, runtime_checkable

from quadrupedgpt.errors import SkillError

log = logging.getLogger(__name__)
WORDS_PER_S = 2.5


@dataclass(frozen=True)
class SpeechRecord:
    """What was said: the text, the WAV file (None without a speech engine), its length, the engine."""

    text: str
    wav_path: str | None
    duration_s: float
    engine: str

    def as_dict(self) -> dict[str, str | float | None]:
        return {"text": self.text, "wav_path": self.wav_path, "duration_s": round(self.duration_s, 3),
                "engine": self.engine}


@runtime_checkable
class Speaker(Protocol):
    def say(self, text: str) -> SpeechRecord: ...


def estimate_duration_s(text: str) -> float:
    return max(0.3, len(text.split()) / WORDS_PER_S)


class SilentSpeaker:
    """Records the text without making a sound."""

    def say(self, text: str) -> SpeechRecord:
        return SpeechRecord(text, None, estimate_duration_s(text), "none")


class EspeakSpeaker:
    """Writes each sentence to ``out_dir/speech_<n>_<hash>.wav`` with espeak-ng."""

    def __init__(self, out_dir: str | Path, voice: str = "en-us", executable: str | None = None,
                 timeout_s: float = 20.0):
        self.out_dir = Path(out_dir)
        self.voice = voice
        self.executable = executable or shutil.which("espeak-ng")
        if self.executable is None:
            raise SkillError("espeak-ng is not installed (apt install espeak-ng); use SilentSpeaker instead")
        self.timeout_s = timeout_s
        self._count = 0

    def say(self, text: str) -> SpeechRecord:
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self._count += 1
        digest = hashlib.sha1(text.encode("utf-8")).hexdigest()[:8]
        path = self.out_dir / f"speech_{self._count:03d}_{digest}.wav"
        try:
            subprocess.run([self.executable, "-v", self.voice, "-w", str(path), "--stdin"],
                           input=text.encode("utf-8"), check=True, capture_output=True, timeout=self.timeout_s)
        except (OSError, subprocess.SubprocessError) as err:
            log.warning("espeak-ng failed (%s); recording the text only", err)
            return SpeechRecord(text, None, estimate_duration_s(text), "none")
        with wave.open(str(path), "rb") as wav:
            duration = wav.getnframes() / float(wav.getframerate())
        return SpeechRecord(text, str(path), duration, "espeak-ng")


def default_speaker(out_dir: str | Path | None) -> Speaker:
    """espeak-ng writing into ``out_dir`` when both exist; otherwise a silent record."""
    if out_dir is not None and shutil.which("espeak-ng"):
        return EspeakSpeaker(out_dir)
    return SilentSpeaker()
