"""The compiler: names, types, static analysis, and the FSA IR with its writers.

``compile_file`` is the one entry point the CLI, the simulator and the robot
runner share: text in, a checked ``FSA`` out, or a ``BadInput`` carrying every
error of the file. Warnings never stop a compile; they ride on ``FSA.warnings``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from missionctl.compiler.fsa import FSA
from missionctl.diagnostics import BadInput, Diagnostic


def compile_file(path: str | Path, libs: Sequence[str | Path] = (), floor_map: Any = None) -> FSA:
    """Compile a mission file; ``floor_map`` (a ``FloorMap``) checks place and room names."""
    from missionctl.language.imports import load_program

    p = Path(path)
    if not p.is_file():
        raise BadInput(Diagnostic(f"no such mission file: {path}" if not p.exists() else f"{path} is not a file"))
    return compile_program(load_program(p, libs), floor_map)


def compile_source(text: str, path: str = "<string>", libs: Sequence[str | Path] = (), floor_map: Any = None) -> FSA:
    """Compile mission text (tests, tools); imports resolve from the current folder and the library path."""
    import tempfile

    from missionctl.language.imports import load_program
    from missionctl.language.parser import parse

    if "import" not in text:  # the common case: no file needed
        return compile_program(_single(parse(text, path), text), floor_map)
    with tempfile.TemporaryDirectory() as tmp:
        where = Path(tmp) / "mission.cdl"
        where.write_text(text, encoding="utf-8")
        return compile_program(load_program(where, (*libs, Path.cwd())), floor_map)


def compile_program(program: Any, floor_map: Any = None) -> FSA:
    """Analyse and lower a loaded program (``language.imports.Program``)."""
    import dataclasses

    from missionctl.compiler.analysis import analyse
    from missionctl.compiler.lints import lint
    from missionctl.compiler.lower import lower

    analysis = analyse(program, floor_map)
    if analysis.errors:
        raise BadInput(analysis.errors)
    fsa = lower(analysis)
    found = [dataclasses.replace(d, source_line=_line(program.sources, d)) for d in lint(fsa)]
    return dataclasses.replace(fsa, warnings=(*fsa.warnings, *found)) if found else fsa


def _line(sources: dict[str, str], d: Diagnostic) -> str | None:
    text = sources.get(d.span.path) if d.span else None
    lines = text.splitlines() if text else []
    return lines[d.span.line - 1] if d.span and 0 < d.span.line <= len(lines) else None


def _single(module: Any, text: str) -> Any:
    """A one-file program, for text without imports."""
    from missionctl.language.imports import Program

    return Program(main=module, modules=(module,), sources={module.path: text})

