"""Map files by kind: ``load_map`` is the one place that tells a map file (YAML) from a MissionLab overlay.

Both become the same validated ``FloorMap``: a map file through its model
(maps.py), an overlay through its reader (overlay.py), which builds the same
document a map file holds and validates it the same way.
"""

from __future__ import annotations

import functools
import hashlib
import threading
from pathlib import Path

from missionctl.deliberative.floormap import FloorMap
from missionctl.deliberative.maps import floor_map_of
from missionctl.deliberative.overlay import overlay_map
from missionctl.diagnostics import BadInput, Span, did_you_mean, utf8_text
from missionctl.yamldoc import read_file

#: the suffixes ``load_map`` reads as MissionLab overlays
OVERLAY_SUFFIXES = (".ovl",)


def load_map(path: str | Path) -> FloorMap:
    """Read and validate a map file (YAML, or a MissionLab ``.ovl``); BadInput with file:line:col for every problem.

    A file read again with the same bytes gives the same map, so what is built once per map (its planner,
    the simulator's wall grid) is built once per file: a batch's variants, the console's runs. The map is
    shared, so no caller may change it. Each thread has its own: GEOS's prepared geometries in a planner
    cannot be used by two threads at once (batch runs on Dask threads crashed so).
    """
    path = Path(path)
    try:
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return _read_map(path)  # the read says why it cannot be read
    return _load_unchanged(str(path.resolve()), digest, str(path), threading.get_ident())


@functools.lru_cache(maxsize=16)
def _load_unchanged(resolved: str, digest: str, given: str, thread: int) -> FloorMap:
    """``load_map`` of a file with these bytes (a bad file is read again each time: its error is not kept)."""
    return _read_map(Path(given))


def _read_map(path: Path) -> FloorMap:
    if path.suffix.lower() in OVERLAY_SUFFIXES:
        return overlay_map(read_map_text(path), str(path))
    try:
        doc = read_file(path, "map")
    except BadInput as e:
        if e.diagnostics and e.diagnostics[0].message.startswith("cannot read map file"):
            raise BadInput.at(e.diagnostics[0].message, hint=_shipped_hint(path)) from None
        raise
    if doc.data is None:
        raise BadInput.at("the map file is empty", Span(str(path), 1, 1))
    return floor_map_of(doc, default_name=path.stem, path=str(path))


def read_map_text(path: Path) -> str:
    """A map file's text (an overlay's); BadInput naming the shipped maps when it cannot be read."""
    try:
        data = path.read_bytes()
    except OSError as e:
        raise BadInput.at(f"cannot read map file {path}: {e.strerror or e}", hint=_shipped_hint(path)) from None
    return utf8_text(data, str(path), "the map file")


def _shipped_hint(path: Path) -> str:
    from missionctl.resources import map_names

    shipped = map_names()
    return did_you_mean(path.stem, shipped) or f"shipped maps: {', '.join(shipped)}"


