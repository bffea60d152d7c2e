"""An opt-in on-disk cache of LMM answers, so benchmark reruns are reproducible and cost nothing.

The key is the sha256 of the model name, the full request (messages with every image replaced by
its hash, response format, temperature) and the sample index. Each entry is one small JSON file.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
from pathlib import Path
from typing import Any

log = logging.getLogger(__name__)


def cache_key(model: str, request: dict[str, Any], sample: int) -> str:
    """A stable key for one sampled answer (``request`` must already hold image hashes, not data)."""
    blob = json.dumps({"model": model, "request": request, "sample": sample},
                      sort_keys=True, ensure_ascii=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


class ResponseCache:
    """Answers by key under ``root`` (created on the first write)."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)

    def _path(self, key: str) -> Path:
        return self.root / key[:2] / f"{key}.json"

    def get(self, key: str) -> str | None:
        path = self._path(key)
        if not path.is_file():
            return None
        try:
            entry = json.loads(path.read_text())
        except (OSError, ValueError):
            log.warning("ignoring an unreadable cache entry %s", path.name)
            return None
        content = entry.get("content") if isinstance(entry, dict) else None
        return content if isinstance(content, str) else None

    def put(self, key: str, content: str) -> None:
        path = self._path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(json.dumps({"content": content}))
        tmp.replace(path)
