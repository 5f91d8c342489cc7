"""``missionctl import``: a MissionLab file to ours, dispatched by its kind in one place.

``IMPORTERS`` maps each kind to the function that turns such a file into the
files of ours to write (``Output``: a name in the output directory and its
text) and the warnings of what was left out. Every importer reports what has
no equivalent as ``BadInput`` at ``file:line:col``, through ``syntax``.
cfgedit's CDL is the ``"cdl"`` entry (``cdl.py``), which the command-file
importer also calls for robots built from a CDL.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

from missionctl.deliberative import overlay
from missionctl.deliberative.loaders import OVERLAY_SUFFIXES, read_map_text
from missionctl.deliberative.maps import dump_map, map_from_dict
from missionctl.diagnostics import BadInput, Diagnostic, Span, utf8_text
from missionctl.missionlab import command
from missionctl.missionlab.command import Output

#: (file, its text, output directory, --mission) -> (files to write, warnings)
Importer = Callable[[Path, str, Path, "Path | None"], tuple[list[Output], list[Diagnostic]]]

_COMMAND_START = re.compile(r"(MISSION\s+NAME|OVERLAY|NEW-ROBOT|UNIT)\b|COMMAND\s+LIST:|IMMEDIATE\s+COMMAND:", re.I)
_OVERLAY_START = re.compile(r"(MISSION-AREA|SITE|ORIGIN|GLOBAL_REF_POINT|HEADING|LOAD-MAP)\b|CONTROL\s+MEASURES:",
                            re.I)
_CDL_START = re.compile(r"(bindArch|instBP|/\*)")


def kind_of(path: Path, text: str) -> str:
    """``overlay``, ``command`` or ``cdl``: by suffix, else by the file's first statement."""
    suffix = path.suffix.lower()
    if suffix in OVERLAY_SUFFIXES:
        return "overlay"
    if suffix == ".cdl":
        return "cdl"
    for line in text.splitlines():
        s = line.strip()
        if not s or s.startswith("--") or re.match(r"SCENARIO\b", s, re.I):  # both formats have SCENARIO
            continue
        for kind, pattern in (("command", _COMMAND_START), ("overlay", _OVERLAY_START), ("cdl", _CDL_START)):
            if pattern.match(s):
                return kind
        break
    raise BadInput.at(f"cannot tell what kind of MissionLab file {path.name} is", Span(str(path), 1, 1),
                      hint="overlays end in .ovl, cfgedit missions in .cdl; command files begin with MISSION NAME, "
                           "OVERLAY or NEW-ROBOT")


def import_file(path: Path, out_dir: Path, mission: Path | None = None) -> tuple[list[Output], list[Diagnostic]]:
    """The files of ours that ``path`` becomes, to be written in ``out_dir``, and the warnings."""
    text = read_map_text(path) if path.suffix.lower() in OVERLAY_SUFFIXES else _read(path)
    kind = kind_of(path, text)
    importer = IMPORTERS[kind]
    if mission is not None and kind != "command":
        raise BadInput.at(f"--mission is for command files; {path.name} is {_TITLES[kind]}")
    outputs, warnings = importer(path, text, out_dir, mission)
    return outputs, sorted(warnings, key=lambda d: (d.span.line, d.span.col) if d.span else (0, 0))


def _read(path: Path) -> str:
    try:
        data = path.read_bytes()
    except OSError as e:
        raise BadInput.at(f"cannot read {path}: {e.strerror or e}") from None
    return utf8_text(data, str(path), path.name)


def import_overlay(path: Path, text: str, out_dir: Path, mission: Path | None = None
                   ) -> tuple[list[Output], list[Diagnostic]]:
    """An overlay as a map file of ours: the same walls, doors, rooms and places, each line saying its source."""
    conv = overlay.convert(text, str(path))
    map_from_dict(conv.document, path=str(path))  # the map must be usable: its errors point into the overlay
    labels = [f'{k.upper()} "{conv.document[k].value}"' for k in ("scenario", "site") if k in conv.document]
    header = [f"{path.stem}: converted by `missionctl import` from the MissionLab overlay {path.name}"
              + (f" ({', '.join(labels)})." if labels else "."),
              "Metres, as MissionLab's overlays are, ORIGIN added; walls are MissionLab's lines given "
              f"{overlay.WALL_THICKNESS:g} m of thickness.",
              "The comment on each line is the overlay line it came from."]
    if conv.warnings:
        header.append("Left out (the import's warnings):")
        header += [f"  line {d.span.line}: {d.message}" for d in conv.warnings if d.span]
    if conv.header:
        header.append("The overlay's own opening comment:")
        header += [f"  {line}" for line in conv.header]
    return [Output(f"{path.stem}.yaml", dump_map(conv.document, conv.sources, header))], conv.warnings


def import_command_file(path: Path, text: str, out_dir: Path, mission: Path | None = None
                        ) -> tuple[list[Output], list[Diagnostic]]:
    """A command file as one scenario per robot (and the missions its COMMAND LIST gives them)."""
    cf = command.read_command_file(path, text)
    cdl_warnings: list[Diagnostic] = []

    def import_cdl(cdl_path: Path, robot: str, out: Path) -> list[Output]:
        """The robot's mission first: the CDL importer writes one ``<robot>.cdl`` per robot (file_stem)."""
        outputs, warnings = IMPORTERS["cdl"](cdl_path, _read(cdl_path), out, None)
        cdl_warnings.extend(w for w in warnings if w not in cdl_warnings)  # two robots of one file: once
        mine = f"{command.file_stem(robot)}.cdl"
        if len(outputs) > 1 and all(o.name != mine for o in outputs):
            raise BadInput.at(f"the cfgedit mission {cdl_path.name} has no robot '{robot}' (it has "
                              f"{', '.join(o.name[:-4] for o in outputs)})", Span(str(cdl_path), 1, 1))
        return sorted(outputs, key=lambda o: o.name != mine)

    outputs, warnings = command.scenarios(cf, out_dir, mission, import_cdl)
    return outputs, warnings + cdl_warnings


def import_cdl(path: Path, text: str, out_dir: Path, mission: Path | None = None
               ) -> tuple[list[Output], list[Diagnostic]]:
    """A cfgedit mission as one mission of ours per robot (``<robot>.cdl``), importing missionlab.cdl."""
    from missionctl.missionlab import cdl

    return cdl.convert(path, text)


_TITLES = {"overlay": "an overlay", "command": "a command file", "cdl": "a cfgedit CDL mission"}

#: the kinds of MissionLab file and their importers
IMPORTERS: dict[str, Importer] = {
    "overlay": import_overlay,
    "command": import_command_file,
    "cdl": import_cdl,
}
