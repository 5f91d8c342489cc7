"""A mission file and everything it imports, each file parsed once.

``import "x.cdl";`` is looked up relative to the importing file, then along
the library path: the project's ``behaviors/`` folder, then the ``--lib``
folders in order. Importing a file twice is harmless; a cycle, a missing file
or a mission in an imported file is an error. Every missing import of a file is
reported in one run.
"""

from __future__ import annotations

import difflib
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from missionctl.diagnostics import BadInput, Diagnostic, Span, utf8_text
from missionctl.language import ast
from missionctl.language.parser import parse
from missionctl.resources import data_dir


@dataclass(frozen=True)
class Program:
    """The compiled file and its imports, in dependency order (imports first, ``main`` last)."""

    main: ast.Module
    modules: tuple[ast.Module, ...]
    sources: dict[str, str] = field(default_factory=dict, compare=False)  # path -> text, for messages


def load_program(path: str | os.PathLike[str], libs: Sequence[str | os.PathLike[str]] = ()) -> Program:
    """Parse ``path`` and, depth first, every file it imports; raises BadInput."""
    loader = _Loader([Path(p) for p in libs])
    main_path = Path(path)
    main = loader.load(main_path, str(path), stack=[])
    return Program(main, tuple(loader.modules), loader.sources)


class _Loader:
    def __init__(self, libs: list[Path]) -> None:
        self.libs = libs
        self.modules: list[ast.Module] = []
        self.sources: dict[str, str] = {}
        self.done: dict[Path, ast.Module] = {}

    def load(self, path: Path, shown: str, stack: list[tuple[Path, str, Span | None]],
             imported_at: Span | None = None) -> ast.Module:
        """Parse one file (once), after loading its imports."""
        key = path.resolve()
        if key in self.done:
            return self.done[key]
        text = _read(path, shown, imported_at)
        self.sources[shown] = text
        module = parse(text, shown)
        stack = stack + [(key, shown, imported_at)]
        errors: list[Diagnostic] = []
        for item in module.items:
            if isinstance(item, ast.Import):
                errors.extend(self._import(item, path, stack))
            elif isinstance(item, ast.MissionDecl) and imported_at is not None:
                # said at the import, which is what the author of the compiled file can change
                errors.append(Diagnostic(
                    f"imported file '{shown}' declares mission '{item.name}' (at {item.span_of('name')}); "
                    "only the compiled file may declare a mission", imported_at))
        if errors:
            raise BadInput(list(dict.fromkeys(errors)))  # a broken file imported twice says so once
        self.done[key] = module
        self.modules.append(module)
        return module

    def _import(self, item: ast.Import, importer: Path,
                stack: list[tuple[Path, str, Span | None]]) -> list[Diagnostic]:
        where = item.span_of("path")
        folders = [importer.parent, data_dir("behaviors"), *self.libs]
        found = _find(item.path, folders)
        if found is None:
            folder = next((f / item.path for f in folders if os.path.isdir(f / item.path)), None)
            if folder is not None:
                return [Diagnostic(f"cannot import '{item.path}': {os.path.normpath(folder)} is a folder, not a "
                                   "mission file", where)]
            return [Diagnostic(f"cannot find import '{item.path}'", where,
                               hint=_near(item.path, _candidates(item.path, folders))
                               or "searched " + ", ".join(f"'{f}'" for f in _shown_folders(folders)))]
        target, shown = found
        keys = [k for k, _, _ in stack]
        if target.resolve() in keys:
            start = keys.index(target.resolve())
            cycle = " -> ".join([s for _, s, _ in stack[start:]] + [shown])
            # said where the cycle is entered, the import nearest the compiled file
            entry = stack[start + 1][2] if start + 1 < len(stack) else where
            return [Diagnostic(f"import cycle: {cycle}", entry)]
        try:
            self.load(target, shown, stack, imported_at=where)
        except BadInput as e:
            return e.diagnostics
        return []


def _find(name: str, folders: Iterable[Path]) -> tuple[Path, str] | None:
    """The first folder's file ``name``, and the path to show for it."""
    if os.path.isabs(name):
        return (Path(name), name) if Path(name).is_file() else None
    for folder in folders:
        candidate = folder / name
        if candidate.is_file():
            return candidate, os.path.normpath(candidate)
    return None


def _candidates(name: str, folders: Iterable[Path]) -> list[str]:
    """The ``.cdl`` files next to where ``name`` was looked for, spelt as an import would."""
    sub = os.path.dirname(name)
    names: list[str] = []
    for folder in folders:
        try:
            names.extend(os.path.join(sub, p.name) for p in sorted((folder / sub).glob("*.cdl")) if p.is_file())
        except OSError:
            continue
    return names


def _near(name: str, candidates: list[str]) -> str | None:
    """"did you mean" on file names alone: shared folders and ``.cdl`` make every path look alike."""
    stems = {Path(c).stem: c for c in candidates}
    close = difflib.get_close_matches(Path(name).stem, list(stems), n=1, cutoff=0.6)
    return f"did you mean '{stems[close[0]]}'?" if close else None


def _shown_folders(folders: list[Path]) -> list[str]:
    return [os.path.normpath(f) or "." for f in folders]


def _read(path: Path, shown: str, imported_at: Span | None) -> str:
    """The file's text, or a clear error (missing, a folder, not UTF-8)."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise BadInput.at(f"cannot read '{shown}': no such file", imported_at) from None
    except IsADirectoryError:
        raise BadInput.at(f"cannot read '{shown}': it is a folder", imported_at) from None
    except OSError as e:
        raise BadInput.at(f"cannot read '{shown}': {e.strerror}", imported_at) from None
    return utf8_text(data, shown, f"'{shown}'")
