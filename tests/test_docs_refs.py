"""The docs point at tests and files that exist: a renamed test or a moved module shows here, not in a reader's
hands."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def test_every_test_the_docs_name_exists():
    missing = []
    for doc in DOCS:
        for file, name in re.findall(r"(test_\w+\.py)::(test_\w+)", doc.read_text(encoding="utf-8")):
            source = ROOT / "tests" / file
            if not source.exists() or not re.search(rf"def {name}\b", source.read_text(encoding="utf-8")):
                missing.append(f"{doc.name}: {file}::{name}")
    assert not missing


def test_every_module_path_the_docs_name_exists():
    missing = []
    for doc in DOCS:
        named = re.findall(r"`((?:missionctl/)?(?:[a-z_]+/)+[a-z_]+\.(?:py|lark|cdl|yaml))`", doc.read_text("utf-8"))
        for path in named:
            candidates = [ROOT / path, ROOT / "missionctl" / path]
            if not any(c.exists() for c in candidates):
                missing.append(f"{doc.name}: {path}")
    assert not missing
