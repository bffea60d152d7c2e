"""A decision cache on disk: one JSON file per (terrain, reasoner, config, controller code).

The key hashes the terrain (name or parameters), the description given to the reasoner, the
reasoner's identity (backend, model, endpoint), the :class:`~quadrupedgpt.adaptation.config.LSSConfig`
and a fingerprint of the locomotion, robot and terrain sources, so a retuned controller never reuses a
stale decision.
"""

from __future__ import annotations

import hashlib
import json
import logging
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

log = logging.getLogger(__name__)
_PACKAGES = ("locomotion", "robot", "terrain", "adaptation")


@cache
def code_fingerprint() -> str:
    """sha256 (16 hex digits) of the sources that decide what a simulation returns."""
    h = hashlib.sha256()
    root = resources.files("quadrupedgpt")
    for pkg in _PACKAGES:
        for path in sorted(Path(str(root / pkg)).rglob("*")):
            if path.suffix in (".py", ".json", ".xml") and path.is_file():
                h.update(path.name.encode())
                h.update(path.read_bytes())
    return h.hexdigest()[:16]


def decision_key(parts: dict[str, Any]) -> str:
    """A stable hash of the key parts (plus the code fingerprint)."""
    blob = json.dumps({**parts, "code": code_fingerprint()}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


class DecisionCache:
    """``get(key)`` / ``put(key, data)`` of JSON-able dicts under ``directory``."""

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)

    def _path(self, key: str) -> Path:
        return self.directory / f"{key}.json"

    def get(self, key: str) -> dict[str, Any] | None:
        path = self._path(key)
        if not path.is_file():
            return None
        try:
            return json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            log.warning("ignoring unreadable cache entry %s: %s", path.name, exc)
            return None

    def put(self, key: str, data: dict[str, Any]) -> None:
        self.directory.mkdir(parents=True, exist_ok=True)
        tmp = self._path(key).with_suffix(".tmp")
        tmp.write_text(json.dumps(data, indent=1))
        tmp.replace(self._path(key))
