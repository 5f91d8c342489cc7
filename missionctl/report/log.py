"""The JSONL log: one JSON object a line, written as the run goes.

Lines are written whole and flushed as they are made, so a run killed half-way
leaves a valid prefix; with the same scenario and seed the file is the same
byte for byte (floats are rounded where they are made, keys keep their order).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import IO

from missionctl.executive.events import Event


class JsonlLog:
    """A listener that appends every event to a file."""

    def __init__(self, path: Path | str) -> None:
        self._file: IO[str] = open(path, "w", encoding="utf-8", buffering=1)

    def __call__(self, event: Event) -> None:
        self._file.write(json.dumps(event.record(), separators=(",", ":")) + "\n")

    def close(self) -> None:
        self._file.close()
