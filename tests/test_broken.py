"""The broken corpus: every kind of mistake gets its message, at its line and column, and exit 1.

Each ``tests/broken/<kind>.cdl`` holds one mistake; its first lines say what
``missionctl check`` must print: ``// expect: LINE:COL: <part of the message>``.
Some once hung (``limit_*``: a trigger that doubles at every level), so each
is checked under a time limit.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from click.testing import CliRunner
from limits import time_limit

from missionctl.cli import main

ROOT = Path(__file__).resolve().parent.parent
CORPUS = sorted((ROOT / "tests" / "broken").glob("*.cdl"))


def expectations(path: Path, comment: str = "//") -> list[tuple[int, int, str]]:
    """The ``expect: LINE:COL: message`` lines of a corpus file's opening comments (``//``, or MissionLab's ``--``)."""
    expect = re.compile(rf"^{re.escape(comment)}\s*expect:\s*(\d+):(\d+):\s*(.+?)\s*$")
    out = []
    for line in path.read_text(encoding="utf-8").splitlines():
        m = expect.match(line)
        if m:
            out.append((int(m.group(1)), int(m.group(2)), m.group(3)))
        elif not line.startswith(comment):
            break
    return out


def assert_import_refused(path: Path, out: Path, comment: str) -> None:
    """``missionctl import`` of a broken MissionLab file (run from the repo's root): exit 1, its one expected
    error at ``file:line:col`` with the line and a caret, and nothing written to ``out``."""
    shown = str(path.relative_to(ROOT))
    (line, col, message), = expectations(path, comment)
    result = CliRunner().invoke(main, ["import", shown, "-o", str(out)])
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output
    lines = result.output.splitlines()
    at = [i for i, ln in enumerate(lines) if ln.startswith(f"{shown}:{line}:{col}: error: ")]
    assert at and message in lines[at[0]], f"expected {shown}:{line}:{col}: ...{message}\ngot:\n{result.output}"
    assert lines[at[0] + 2].strip().startswith("^"), result.output
    assert not out.exists()  # nothing half-written


def test_the_corpus_has_at_least_30_kinds_of_mistake() -> None:
    assert len(CORPUS) >= 30
    assert all(expectations(p) for p in CORPUS), [p.name for p in CORPUS if not expectations(p)]


@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_broken_mission_is_reported_where_it_is_wrong(path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    shown = f"tests/broken/{path.name}"
    with time_limit(20):
        result = CliRunner().invoke(main, ["check", shown])
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output
    for line, col, message in expectations(path):
        prefix = f"{shown}:{line}:{col}: error: "
        hits = [ln for ln in result.output.splitlines() if ln.startswith(prefix)]
        assert any(message in h for h in hits), f"expected {prefix}...{message}\ngot:\n{result.output}"


def test_a_folder_imported_as_a_mission_is_said_to_be_one(tmp_path):
    (tmp_path / "lib.cdl").mkdir()
    (tmp_path / "m.cdl").write_text('import "lib.cdl";\n'
                                    "mission M { start state A; terminal state B; A -> B when t > 1 s; }\n")
    result = CliRunner().invoke(main, ["check", str(tmp_path / "m.cdl")])
    assert result.exit_code == 1
    assert f"m.cdl:1:8: error: cannot import 'lib.cdl': {tmp_path / 'lib.cdl'} is a folder, not a mission file" \
        in result.output and "did you mean" not in result.output
