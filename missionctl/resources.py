"""Where the shipped data folders (grammar, behaviors, missions, maps) are, and the shipped files by name.

In a wheel they live inside the package (``missionctl/_data``); in a source
checkout (editable install, tests) they are the top-level folders of the repo.
A name that cannot be a file's (too long, a NUL) is no shipped name: the
lookups answer "not shipped" and leave the error to the file's reader.
"""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


@cache
def data_dir(name: str) -> Path:
    """The folder ``name`` (``grammar``, ``behaviors``, ``missions``, ``maps``)."""
    for base in (_PACKAGE / "_data", _PACKAGE.parent):
        if (base / name).is_dir():
            return base / name
    raise FileNotFoundError(f"missionctl data folder {name!r} is missing from the installation")


def scenario_path(name_or_path: str) -> Path:
    """A scenario given by name (``no_helpers``) or by path."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or os.path.exists(p):
        return p
    return data_dir("missions") / "scenarios" / f"{name_or_path}.yaml"


def map_path(name_or_path: str | Path, base: Path | None = None) -> Path:
    """A map given by path (a map file, or a MissionLab ``.ovl``; relative to ``base`` if given), or by the name
    of a shipped one (``office``)."""
    p = Path(name_or_path)
    here = base / p if base is not None else p
    shipped = data_dir("maps") / f"{p}.yaml"
    if (p.suffix.lower() in (".yaml", ".yml", ".ovl") or os.path.exists(here) or len(p.parts) != 1
            or not os.path.exists(shipped)):  # os.path's tests: False, not an error, for a name no disk takes
        return here
    return shipped


def scenario_names() -> list[str]:
    """The names of the shipped scenarios, for "did you mean"."""
    return sorted(p.stem for p in (data_dir("missions") / "scenarios").glob("*.yaml"))


def map_names() -> list[str]:
    """The names of the shipped maps, for "did you mean"."""
    return sorted(p.stem for p in data_dir("maps").glob("*.yaml"))
