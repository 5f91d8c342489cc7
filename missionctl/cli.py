"""The ``missionctl`` command line: thin click commands over the library.

Each command parses its options, checks the files it is to write, calls one
library function and maps errors to exit codes (0 ok, 1 bad input, 2 usage,
3 robot failure, 70 internal error, 130 Ctrl-C). Heavy modules
(numpy, shapely, matplotlib) are imported inside the commands that use them,
so ``missionctl --help`` starts fast.
"""

from __future__ import annotations

import errno
import functools
import math
import os
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import click

from missionctl import __version__
from missionctl.diagnostics import BadInput, Diagnostic, RobotFailure
from missionctl.shutdown import INTERRUPTED, signals_unwind


class Number(click.FloatRange):
    """A float option within a range, and finite: click's range lets ``nan`` through (every comparison with it is
    false), and ``inf`` s of delay or a speed of ``inf`` x are no settings."""

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        x = super().convert(value, param, ctx)
        if not math.isfinite(x):
            self.fail(f"{value!r} is not a finite number.", param, ctx)
        return x


#: a seed, as a scenario's ``seed:`` takes one (docs/formats.md, limits: whole numbers up to 2^63 - 1)
_SEED = click.IntRange(0, 2**63 - 1)


class Output(click.Path):
    """A file a command writes: checked before any work starts (``_check_outputs``), so an unwritable place is
    a clear error at once (exit 1) rather than after a whole simulation. ``folder_ok``: a folder may be given
    (written into), and missing folders are made."""

    def __init__(self, folder_ok: bool = False, image: bool = False) -> None:
        super().__init__(path_type=Path)
        self.folder_ok = folder_ok
        self.image = image  # a figure: its extension names a format matplotlib writes


def _image_format(path: Path) -> None:
    """Raise ValueError unless ``path``'s extension is a format matplotlib writes (it says so only after the run,
    and writes ``plot.png`` when asked for ``plot``)."""
    from matplotlib.backend_bases import FigureCanvasBase

    formats = FigureCanvasBase.get_supported_filetypes()
    if path.suffix.lower().lstrip(".") not in formats:
        given = f"'{path.suffix}' is not an image format" if path.suffix else "no extension says the image's format"
        raise ValueError(f"{given}: give one of {', '.join('.' + f for f in sorted(formats))}")


def _check_outputs(params: list[click.Parameter], values: dict[str, Any]) -> None:
    """Each given ``Output`` can be written: its folder exists (or can be made) and takes a new file, or it is a
    file that can be written. Tried for real (a temporary file), so read-only disks and /proc count too."""
    for param in params:
        path = values.get(param.name or "")
        if isinstance(param.type, Output) and path is not None:
            try:
                if param.type.image:
                    _image_format(path)
                _writable(path, param.type.folder_ok)
            except OSError as e:
                raise BadInput.at(f"{max(param.opts, key=len)} {path}: cannot write there: {e.strerror or e}") \
                    from None
            except ValueError as e:
                raise BadInput.at(f"{max(param.opts, key=len)} {path}: {e}") from None


def _writable(path: Path, folder_ok: bool) -> None:
    """Raise OSError or ValueError (the reason) unless ``path`` can be written."""
    import tempfile

    if path.is_dir() and not folder_ok:
        raise ValueError("is a folder, not a file")
    folder = path if path.is_dir() else path.parent
    while folder_ok and not folder.exists() and folder != folder.parent:  # missing folders will be made
        folder = folder.parent
    if not folder.exists():
        raise ValueError(f"no folder {folder}")
    if not folder.is_dir():
        raise ValueError(f"{folder} is not a folder")
    if path.is_file():
        open(path, "ab").close()  # append mode: tried, not truncated
    elif path.exists() and not path.is_dir():  # /dev/null, a terminal, a pipe: opened without waiting for a reader
        os.close(os.open(path, os.O_WRONLY | os.O_APPEND | os.O_NONBLOCK))
    elif folder_ok:
        tempfile.TemporaryFile(dir=folder).close()
    else:  # the name itself may be refused (too long, say): a file by that name, made and removed
        path.touch(exist_ok=False)
        path.unlink()


#: errors of writing that say the machine has no room (a full disk, a quota, a file too large), not a bug
_FULL = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG}


def _reports_errors(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Turn library errors into messages and exit codes, never tracebacks; check the outputs before the work."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            ctx = click.get_current_context(silent=True)
            if ctx is not None and ctx.command is not None:
                _check_outputs(ctx.command.params, kwargs)
            return fn(*args, **kwargs)
        except BadInput as e:
            _echo(e.diagnostics)
            n = sum(d.is_error for d in e.diagnostics)
            if n > 1:
                click.echo(f"{n} errors", err=True)
            sys.exit(1)
        except RobotFailure as e:
            click.echo(f"robot failure: {e}", err=True)
            sys.exit(3)
        except KeyboardInterrupt:  # Ctrl-C: whatever the command started has been stopped on the way here
            click.echo("interrupted", err=True)
            sys.exit(INTERRUPTED)
        except (click.exceptions.Exit, click.ClickException, SystemExit):
            raise
        except BrokenPipeError:  # `missionctl ... | head`: the reader has gone, nothing more to say
            sys.stderr.close()
            os._exit(0)
        except Exception as e:  # a bug of ours, not the user's input: say so briefly
            if isinstance(e, OSError) and e.errno in _FULL:  # a full disk or quota: the machine's, not a bug
                click.echo(f"missionctl: cannot write: {e.strerror}", err=True)
                sys.exit(1)
            if os.environ.get("MISSIONCTL_DEBUG"):
                raise
            click.echo(f"missionctl: internal error: {type(e).__name__}: {e}\n"
                       "(set MISSIONCTL_DEBUG=1 to see the traceback, and please report it)", err=True)
            sys.exit(70)

    return wrapper


class _Commands(click.Group):
    """missionctl's commands; what click itself writes (``--help``, ``--version``, usage) meets a full disk as
    the commands' own output does (``_reports_errors``), not with a traceback."""

    def main(self, *args: Any, **kwargs: Any) -> Any:
        try:
            return super().main(*args, **kwargs)
        except OSError as e:
            if e.errno not in _FULL:
                raise
            sys.stderr.write(f"missionctl: cannot write: {e.strerror}\n")
            sys.exit(1)


@click.group(cls=_Commands, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="missionctl")
def main() -> None:
    """Motivated, behavior-based robot missions (Stoytchev & Arkin, 2004).

    Missions are written in a CDL-style language, compiled to an FSA, and run
    against the built-in simulator or a Nomad 200.
    """
    # A run's numpy work is a few small arrays a tick, which BLAS threads never speed up: started, they spin
    # (0.1 s of CPU at each process's start, on every core, in every batch worker too, which inherit this)
    # and take signals meant for the main thread. Set before numpy is imported; a user's own setting wins.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


_lib_option = click.option(
    "--lib", "libs", multiple=True, type=click.Path(exists=True, file_okay=False, path_type=Path),
    help="Extra folder to search for imports (after the importing file's folder).",
)
def _shipped_map(ctx: click.Context, param: click.Parameter, value: Path | None) -> Path | None:
    """``--map office`` is the shipped ``maps/office.yaml``; a path is a path."""
    from missionctl.resources import map_path

    return None if value is None else map_path(value)


_map_option = click.option(
    "--map", "map_path", type=click.Path(dir_okay=False, path_type=Path), callback=_shipped_map,
    help="Floor plan (a map file, a MissionLab .ovl overlay, or a shipped map's name): checks place names and "
         "expands planned legs.",
)


def _echo(*groups: Iterable[Diagnostic]) -> None:
    """Diagnostics on stderr, each with its place, its source line and a caret."""
    for group in groups:
        for d in group:
            click.echo(d.render(), err=True)


def _load_map(path: Path) -> Any:
    """The map at ``path``, its warnings (what a converted overlay left out) on stderr."""
    from missionctl.deliberative.loaders import load_map

    floor_map = load_map(path)
    _echo(floor_map.warnings)
    return floor_map


@main.command("compile")
@click.argument("mission", type=click.Path(dir_okay=False, path_type=Path))
@_map_option
@_lib_option
@click.option("--format", "fmt", type=click.Choice(["text", "json", "dot", "mermaid"]), default="text",
              show_default=True)
@click.option("-o", "--output", type=Output(), help="Write here, not stdout.")
@_reports_errors
def compile_cmd(mission: Path, map_path: Path | None, libs: tuple[Path, ...], fmt: str, output: Path | None) -> None:
    """Compile MISSION to its FSA (text, json, dot or mermaid)."""
    from missionctl.compiler.writers import write

    fsa, preview, _ = _compiled(mission, map_path, libs)
    text = write(fsa, fmt, preview.legs if preview is not None else None)
    if output is None:
        click.echo(text, nl=False)
    else:
        try:
            output.write_text(text, encoding="utf-8")
        except OSError as e:
            raise BadInput.at(f"cannot write {output}: {e.strerror}") from None


def _compiled(mission: Path, map_path: Path | None, libs: tuple[Path, ...],
              start: str | tuple[float, ...] = "home") -> tuple[Any, Any, Any]:
    """The FSA and, with a map, its plan preview from ``start`` (the same planning for compile and check) and the
    map; warnings echoed."""
    from missionctl.compiler import compile_file

    floor_map = _load_map(map_path) if map_path is not None else None
    fsa = compile_file(mission, libs, floor_map)
    preview = None
    if floor_map is not None:  # the planner (numpy, shapely) only for a map: a plain check starts 0.2 s sooner
        from missionctl.deliberative.preview import plan_preview

        preview = plan_preview(fsa, floor_map, start)
    _echo(fsa.warnings, preview.warnings if preview is not None else ())
    return fsa, preview, floor_map


@main.command("check")
@click.argument("mission", type=click.Path(dir_okay=False, path_type=Path))
@_map_option
@_lib_option
@click.option("--timeline", is_flag=True,
              help="Also say when each motivated condition can become true in its state (docs/timeline.md).")
@click.option("--scenario", help="With --timeline: when the operator events come, the map and the start, from this "
                                 "scenario (a shipped name or a file).")
@click.option("--json", "as_json", is_flag=True, help="With --timeline: print the timeline as JSON.")
@_reports_errors
def check_cmd(mission: Path, map_path: Path | None, libs: tuple[Path, ...], timeline: bool, scenario: str | None,
              as_json: bool) -> None:
    """Report the errors and warnings of MISSION, nothing else (with --timeline, its motivational timeline)."""
    if (as_json or scenario) and not timeline:
        raise click.UsageError(f"{'--json' if as_json else '--scenario'} goes with --timeline")
    events: dict[tuple[str, str], tuple[float, ...]] | None = None
    start: str | tuple[float, ...] = "home"  # runs and scenarios start at `home` unless told otherwise
    if scenario is not None:
        from missionctl.robots.sim.scenario import load_scenario

        sc = load_scenario(scenario)
        map_path, start = map_path or sc.map_path, sc.start
        events = {}
        for e in sc.events:
            events[(e.kind, e.name)] = (*events.get((e.kind, e.name), ()), e.at)
    fsa, preview, floor_map = _compiled(mission, map_path, libs, start)
    n = len(fsa.warnings) + (len(preview.warnings) if preview is not None else 0)
    if timeline:
        import json

        from missionctl.compiler.timeline import render
        from missionctl.compiler.timeline import timeline as analyse

        heading = start[2] if not isinstance(start, str) else (
            floor_map.places[start].pose[2] if floor_map is not None and start in floor_map.places else None)
        result = analyse(fsa, preview.legs if preview is not None else None, heading,
                         events={k: tuple(sorted(v)) for k, v in events.items()} if events is not None else None)
        click.echo(json.dumps(result.json(), indent=2) if as_json else render(result))
        _echo(result.warnings)
        n += len(result.warnings)
    click.echo(f"{mission}: ok" + (f", {n} warning{'s' if n > 1 else ''}" if n else ""), err=True)


@main.command("plan")
@click.option("--map", "map_path", required=True, type=click.Path(dir_okay=False, path_type=Path),
              callback=_shipped_map, help="Floor plan: a map file, a MissionLab .ovl, or a shipped map's name.")
@click.option("--from", "start", required=True, help="A place of the map or x,y in metres.")
@click.option("--to", "goal", required=True, help="A place of the map or x,y in metres.")
@click.option("--json", "as_json", is_flag=True, help="Print the plan as JSON.")
@click.option("--plot", type=Output(image=True), help="Draw map, regions, graph and path.")
@_reports_errors
def plan_cmd(map_path: Path, start: str, goal: str, as_json: bool, plot: Path | None) -> None:
    """Plan a path between two places of a floor plan."""
    import json

    from missionctl.deliberative.planner import plan_between, planner_for

    floor_map = _load_map(map_path)
    result = plan_between(floor_map, start, goal)
    if plot is not None:
        from missionctl.deliberative.plot import save_plan_plot

        save_plan_plot(plot, planner_for(floor_map), result)
    if as_json:
        click.echo(json.dumps(result.to_json()))
        return
    click.echo(f"{floor_map.name}: {start} -> {goal}: {result.length:.2f} m through {result.regions} regions")
    for x, y in result.waypoints:
        click.echo(f"  {x:8.3f} {y:8.3f}")


@main.command("map")
@click.argument("map_path", metavar="MAP", type=click.Path(dir_okay=False, path_type=Path), callback=_shipped_map)
@click.option("--json", "as_json", is_flag=True, help="Print the map as JSON (missionctl-map/1).")
@click.option("--plot", type=Output(image=True), help="Draw the map with its names.")
@_reports_errors
def map_cmd(map_path: Path, as_json: bool, plot: Path | None) -> None:
    """Show a map (a map file or a MissionLab overlay): walls, doors, rooms, places, bounds, warnings."""
    import json

    from missionctl.deliberative.mapview import map_json, map_text

    floor_map = _load_map(map_path)
    if plot is not None:
        from missionctl.deliberative.plot import save_map_plot

        save_map_plot(plot, floor_map)
    click.echo(json.dumps(map_json(floor_map)) if as_json else map_text(floor_map), nl=as_json)


@main.command("import")
@click.argument("source", metavar="FILE", type=click.Path(dir_okay=False, path_type=Path))
@click.option("-o", "--output", type=Output(folder_ok=True),
              help="Where to write: a file when the import gives one file, else a directory (made if missing).")
@click.option("--mission", type=click.Path(dir_okay=False, path_type=Path),
              help="For a command file: the mission (of ours) its robots run, instead of their own.")
@_reports_errors
def import_cmd(source: Path, output: Path | None, mission: Path | None) -> None:
    """Turn a MissionLab file into ours: an overlay into a map, a command file into scenarios."""
    from missionctl.missionlab.convert import import_file

    as_dir = output is not None and (output.is_dir() or not output.suffix)
    out_dir = Path(".") if output is None else output if as_dir else output.parent
    outputs, warnings = import_file(source, out_dir, mission)
    _echo(warnings)
    if len(outputs) > 1 and not as_dir:
        names = ", ".join(o.name for o in outputs)
        raise click.UsageError(f"{source} gives {len(outputs)} files ({names}): give -o DIRECTORY")
    if output is None:
        click.echo(outputs[0].text, nl=False)
        return
    targets = [(out_dir / o.name if as_dir else output, o.text) for o in outputs]
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        for target, text in targets:
            target.write_text(text, encoding="utf-8")
    except OSError as e:
        raise BadInput.at(f"cannot write {e.filename}: {e.strerror}") from None
    click.echo(f"wrote {', '.join(str(t) for t, _ in targets)}", err=True)


def _check_console(ctx: click.Context, param: click.Parameter, value: str | None) -> str | None:
    if value is not None:
        from missionctl.console.server import parse_address

        try:
            parse_address(value)
        except ValueError as e:
            raise click.BadParameter(str(e)) from None
    return value


def _console_options(fn: Callable[..., Any]) -> Callable[..., Any]:
    fn = click.option("--hold", is_flag=True, help="Keep serving the console after the run, until Ctrl-C.")(fn)
    return click.option("--console", "console_at", metavar="[HOST:]PORT", callback=_check_console,
                        help="Serve the operator console here while the mission runs (host 127.0.0.1 unless "
                             "given; any other host needs the token it prints).")(fn)


def _console(where: str | None, hold: bool, mission: Any, floor_map: Any, pace: Any) -> Any:
    """The run's console (``console.server.Console``), or None without ``--console``."""
    if where is None:
        if hold:
            raise click.UsageError("--hold keeps the console serving: give --console too")
        return None
    try:
        import starlette  # noqa: F401
        import uvicorn  # noqa: F401
    except ImportError as e:
        raise click.UsageError(f"the console needs its extra ({e.name} is missing): "
                               "pip install 'missionctl[console]'") from None
    from missionctl.console.server import Console

    return Console(where, mission, floor_map, pace=pace, hold=hold, say=lambda line: click.echo(line, err=True))


@main.command("sim")
@click.option("--scenario", required=True, help="A shipped scenario name or a scenario file.")
@click.option("--seed", type=_SEED, help="Overrides the scenario's seed.")
@click.option("--log", "log_path", type=Output(), help="JSONL event log.")
@click.option("--plot", type=Output(image=True), help="Motivations over time (Fig. 7).")
@click.option("--trajectory", type=Output(image=True), help="Map and paths (Fig. 3).")
@click.option("--without", "without", multiple=True, metavar="NAME",
              help="Leave out a process, reaction, trigger's effects or exception (repeatable): a what-if run.")
@click.option("--json", "as_json", is_flag=True, help="Print the run's summary as JSON.")
@click.option("--quiet", is_flag=True, help="No live view.")
@click.option("--realtime", is_flag=True, help="Run at wall-clock speed (as --speed 1).")
@click.option("--speed", type=Number(min=0.01), metavar="K",
              help="Run at K x wall-clock speed (with --console, 1 unless given).")
@_console_options
@_reports_errors
def sim_cmd(scenario: str, seed: int | None, log_path: Path | None, plot: Path | None, trajectory: Path | None,
            without: tuple[str, ...], as_json: bool, quiet: bool, realtime: bool, speed: float | None,
            console_at: str | None, hold: bool) -> None:
    """Run a scenario's mission in the built-in simulator."""
    import contextlib
    import json

    from missionctl.app import prepare, simulate
    from missionctl.compiler.without import without as leave_out
    from missionctl.report.plots import Recorder

    prepared = prepare(scenario)
    leave_out(prepared.mission, without)  # unknown names are an error before the run
    _echo(prepared.floor_map.warnings, prepared.mission.warnings)  # as `check` gives them, before the run
    listeners: list[Any] = []
    recorder = Recorder()
    if plot or trajectory:
        listeners.append(recorder)
    log = None
    if log_path:
        from missionctl.report.log import JsonlLog

        log = JsonlLog(log_path)
        listeners.append(log)
    pace = None
    if realtime or speed is not None or console_at:
        from missionctl.robots.sim.pace import Pace

        pace = Pace(speed or 1.0)
    console = _console(console_at, hold, prepared.mission, prepared.floor_map, pace)
    if console is not None:
        listeners.append(console.hub)
    live = None
    if not quiet and not as_json and sys.stderr.isatty():
        from missionctl.report.live import LiveView

        live = LiveView(f"missionctl sim: {prepared.scenario.name}", prepared.mission.thresholds())
        listeners.append(live)
    on_tick = None  # after every tick: the console shows the world and keeps to the pace, or the pace alone
    if console is not None:
        on_tick = console.on_tick
    elif pace is not None:
        on_tick = lambda world: pace(world.t)  # noqa: E731
    try:
        with signals_unwind(), console or contextlib.nullcontext(), live or contextlib.nullcontext():
            summary = simulate(prepared, seed, listeners, operator=console.input if console else None,
                               on_tick=on_tick, without=without)
    finally:
        if log:
            log.close()
    _draw(recorder, plot, trajectory, prepared.floor_map)
    if as_json:
        click.echo(json.dumps(summary.as_json(), indent=2))
    else:
        click.echo(f"{summary.scenario}: outcome {summary.outcome} after {summary.sim_time:.1f} s "
                   f"({summary.ticks} ticks), pose error {summary.pose_error} m")
        for tr in summary.transitions:
            click.echo(f"  {tr['t']:7.1f} s  {tr['from']} -> {tr['to']}  ({tr['cause']})")
        for f in summary.faults:
            click.echo(f"  {f['t']:7.1f} s  fault ({f['kind']}): {f['detail']}")
    if console is not None:
        sys.stdout.flush()
        console.wait()


def _draw(recorder: Any, fig7: Path | None, trajectory: Path | None, floor_map: Any) -> None:
    """The paper's Fig. 7 and Fig. 3 of a recorded run, where asked."""
    if fig7:
        from missionctl.report.plots import plot_motivations

        plot_motivations(recorder, fig7)
    if trajectory:
        from missionctl.report.plots import plot_trajectory

        plot_trajectory(recorder, floor_map, trajectory)


@main.command("plot")
@click.argument("log_path", metavar="LOG.jsonl", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--fig7", type=Output(image=True), help="Motivations over time (Fig. 7).")
@click.option("--trajectory", type=Output(image=True), help="Map and paths (Fig. 3).")
@_map_option
@_reports_errors
def plot_cmd(log_path: Path, fig7: Path | None, trajectory: Path | None, map_path: Path | None) -> None:
    """Draw the figures of a run from its log, simulated or on the robot.

    The map of --trajectory is the one the log names (a shipped map), unless --map gives it.
    """
    from missionctl.report.log import read_log
    from missionctl.report.plots import Recorder

    if not fig7 and not trajectory:
        raise click.UsageError("give --fig7 FILE.png, --trajectory FILE.png, or both")
    recorder = Recorder.of(read_log(log_path))
    floor_map = None
    if trajectory:
        from missionctl.deliberative.loaders import load_map
        from missionctl.resources import map_path as shipped

        named = recorder.about.get("map")
        if map_path is None and not named:
            raise BadInput.at(f"{log_path} does not say which map the run was on: give --map MAP")
        where = map_path or shipped(str(named))
        if map_path is None and not where.exists():
            raise BadInput.at(f"{log_path} ran on map '{named}', which is not a shipped map: give --map MAP")
        floor_map = load_map(where)
    _draw(recorder, fig7, trajectory, floor_map)


@main.command("why")
@click.argument("log_path", metavar="LOG.jsonl", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--at", "at", type=Number(), required=True, metavar="T", help="Seconds of mission time.")
@click.option("--json", "as_json", is_flag=True, help="Print the explanation as JSON.")
@_reports_errors
def why_cmd(log_path: Path, at: float, as_json: bool) -> None:
    """Explain the transition or exception taken at (or last before) T from the run's log.

    Its condition, the values it read, and each motivation's value as the sum of
    its writes since it was last set, by writer and statement.
    """
    import json

    from missionctl.report.log import read_log
    from missionctl.report.why import explain, render

    e = explain(read_log(log_path), at)
    click.echo(json.dumps(e, indent=2) if as_json else render(e))


@main.command("diff")
@click.argument("log_a", metavar="LOG_A", type=click.Path(dir_okay=False, path_type=Path))
@click.argument("log_b", metavar="LOG_B", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--json", "as_json", is_flag=True, help="Print the comparison as JSON.")
@_reports_errors
def diff_cmd(log_a: Path, log_b: Path, as_json: bool) -> None:
    """From when two runs differ, and their transitions side by side."""
    import json

    from missionctl.report.diff import compare, render
    from missionctl.report.log import read_log

    d = compare(read_log(log_a), read_log(log_b))
    click.echo(json.dumps(d, indent=2) if as_json else render(d, (str(log_a), str(log_b))))


@main.command("run")
@click.option("--robot", type=click.Choice(["nomad"]), required=True)
@click.option("--port", required=True, help="pyserial URL: /dev/ttyUSB0, socket://host:65001, loop://")
@click.option("--baud", type=int, default=38400, show_default=True)
@click.option("--map", "map_path", required=True, type=click.Path(dir_okay=False, path_type=Path),
              callback=_shipped_map, help="Floor plan: a map file, a MissionLab .ovl, or a shipped map's name.")
@click.option("--start", default="home", show_default=True, help="PLACE or x,y,heading_deg")
@click.argument("mission", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--log", "log_path", type=Output(), help="JSONL event log.")
@click.option("--events", "events_path", type=click.Path(dir_okay=False, path_type=Path),
              help="Scripted operator commands instead of the terminal.")
@_lib_option
@click.option("--speed", type=Number(min=0.01), default=1.0, show_default=True,
              help="Mission seconds per wall-clock second: only to rehearse against `nomad-sim --speed`.")
@click.option("--lockstep", is_flag=True,
              help="Let one tick of mission time pass per cycle, without waiting for the wall clock: only to "
                   "rehearse against `nomad-sim --lockstep`.")
@click.option("--quiet", is_flag=True, help="Do not echo the mission's events on stderr.")
@_console_options
@_reports_errors
def run_cmd(robot: str, port: str, baud: int, map_path: Path, start: str, mission: Path,
            log_path: Path | None, events_path: Path | None, libs: tuple[Path, ...], speed: float,
            lockstep: bool, quiet: bool, console_at: str | None, hold: bool) -> None:
    """Run MISSION on a real Nomad 200.

    While it runs, type operator commands on standard input, one a line:
    `request fax_delivery from office_12`, `press fax_loaded`; or use the
    page `--console` serves.
    """
    import contextlib

    from missionctl.app import prepare_run, run_on_robot
    from missionctl.report.console import EventEcho
    from missionctl.robots.clock import SteppedClock, WallClock

    if lockstep and speed != 1.0:
        raise click.UsageError("give --speed or --lockstep, not both")
    prepared = prepare_run(mission, map_path, start, libs)
    _echo(prepared.floor_map.warnings, prepared.mission.warnings)  # as `check` gives them, before the run
    listeners: list[Any] = [] if quiet else [EventEcho(lambda line: click.echo(line, err=True))]
    log = None
    if log_path:
        from missionctl.report.log import JsonlLog

        log = JsonlLog(log_path)
        listeners.insert(0, log)
    console = _console(console_at, hold, prepared.mission, prepared.floor_map, None)
    if console is not None:
        listeners.append(console.hub)
    try:
        with console or contextlib.nullcontext():
            summary = run_on_robot(prepared, port, baud, events_path=events_path, operator_stream=sys.stdin,
                                   clock=SteppedClock() if lockstep else WallClock(speed), listeners=listeners,
                                   operator=console.input if console else None,
                                   on_operator_error=lambda msg: click.echo(f"operator: {msg}", err=True))
    except KeyboardInterrupt:
        click.echo("interrupted: the robot was told to stop", err=True)
        sys.exit(130)
    finally:
        if log:
            log.close()
    click.echo(f"{summary.scenario}: outcome {summary.outcome} after {summary.sim_time:.1f} s")
    if console is not None:
        sys.stdout.flush()
        console.wait()


_probability = Number(0.0, 1.0)


@main.command("nomad-sim")
@click.option("--pty", "use_pty", is_flag=True, help="Serve on a pseudo-terminal (default).")
@click.option("--listen", help="Serve on HOST:PORT instead.")
@click.option("--scenario", default="helpers", show_default=True)
@click.option("--empty", is_flag=True, help="An empty world and a perfect body, instead of the scenario's.")
@click.option("--drop", type=_probability, default=0.0, help="Probability a reply is lost.")
@click.option("--corrupt", type=_probability, default=0.0, help="Probability a reply has a bit flipped.")
@click.option("--nak", type=_probability, default=0.0, help="Probability of a NAK instead of the reply.")
@click.option("--noise", type=_probability, default=0.0, help="Probability of stray bytes before a reply.")
@click.option("--delay", type=Number(min=0.0), default=0.0, help="Seconds every reply is late.")
@click.option("--die-after", type=Number(min=0.0), help="Disconnect this many s after the first command.")
@click.option("--hang-after", type=Number(min=0.0), help="Fall silent this many s after the first command.")
@click.option("--baud", type=click.IntRange(min=300), help="Pace the line as if at this baud rate.")
@click.option("--seed", type=_SEED, default=0, show_default=True, help="Seed of the fault draws.")
@click.option("--bumper-lsb-first", is_flag=True, help="Send the bumper bytes least significant first.")
@click.option("--zr-time", type=Number(min=0.0), default=0.0, help="Seconds zr takes.")
@click.option("--zr-reply-when-done", is_flag=True, help="Answer zr only when zeroing ends.")
@click.option("--watchdog-resets", type=click.Choice(["motion", "any"]), default="motion", show_default=True,
              help="Which commands reset the conf_tm watchdog.")
@click.option("--trace", is_flag=True, help="Print every command received (stderr).")
@click.option("--speed", type=Number(min=0.01), default=1.0, show_default=True,
              help="Robot seconds per wall-clock second (rehearse faster with `run --speed` the same).")
@click.option("--lockstep", is_flag=True,
              help="Robot time moves on 0.1 s with each vm, the host's cycle, and not otherwise "
                   "(rehearse with `run --lockstep`).")
@_reports_errors
def nomad_sim_cmd(use_pty: bool, listen: str | None, scenario: str, empty: bool, drop: float, corrupt: float,
                  nak: float, noise: float, delay: float, die_after: float | None, hang_after: float | None,
                  baud: int | None, seed: int, bumper_lsb_first: bool, zr_time: float, zr_reply_when_done: bool,
                  watchdog_resets: str, trace: bool, speed: float, lockstep: bool) -> None:
    """A software Nomad 200 speaking Ndirect, its body moved by the simulator.

    The first line printed is what to give `run --port`: the pseudo-terminal's
    path, or a socket:// URL. The lines after it are the simulated people's
    requests and button presses, as an operator types them for `run`. It
    serves until interrupted.
    """
    from missionctl.robots.clock import SteppedClock, WallClock
    from missionctl.robots.nomad import server as nomad

    if use_pty and listen:
        raise click.UsageError("give --pty or --listen, not both")
    if lockstep:
        timed = [name for name, given in (("--speed", speed != 1.0), ("--delay", delay), ("--baud", baud),
                                          ("--zr-time", zr_time)) if given]
        if timed:  # each needs robot time to pass while the host waits: in lockstep it passes only with a vm
            raise click.UsageError(f"--lockstep cannot be combined with {', '.join(timed)}")
    body = nomad.KinematicBody() if empty else nomad.scenario_body(scenario)
    faults = nomad.FaultPlan(drop=drop, corrupt=corrupt, nak=nak, noise=noise, delay=delay, die_after=die_after,
                             hang_after=hang_after, baud=baud, seed=seed)

    def report(kind: str, detail: str) -> None:
        if kind == "operator":  # the simulated people's requests and presses, as a host's operator types them
            click.echo(detail)
            sys.stdout.flush()
        elif trace or kind != "command":
            click.echo(f"nomad-sim: {kind}: {detail}", err=True)

    def announce(where: str) -> None:
        click.echo(where)
        sys.stdout.flush()

    robot = nomad.NomadServer(body, faults=faults, bumper_msb_first=not bumper_lsb_first, zr_duration=zr_time,
                              zr_reply_when_done=zr_reply_when_done, watchdog_resets=watchdog_resets,
                              on_event=report, clock=SteppedClock() if lockstep else WallClock(speed),
                              lockstep=lockstep)
    try:
        nomad.serve_forever(robot, listen, announce)
    except KeyboardInterrupt:
        pass



def _variants(scenario: str | None, compare: tuple[str, str] | None) -> list[tuple[str, str]]:
    """(scenario, overrides) of each batch. ``--compare``'s two are scenarios, or with ``--scenario`` its
    overrides: there, anything that is not a scenario is an override, refused as one if it has no ``=``."""
    from missionctl.resources import scenario_path

    def is_scenario(v: str) -> bool:
        return bool(v) and os.path.isfile(scenario_path(v))

    if not compare:
        assert scenario is not None  # the command refuses neither
        return [(scenario, "")]
    if scenario is None:
        for v in compare:
            if "=" in v and not is_scenario(v):
                raise BadInput.at(f"--compare {v}: KEY=VALUE overrides a scenario's settings; give that scenario "
                                  "with --scenario", hint="such as: missionctl batch --scenario fax_trials "
                                  "--compare localization=none localization=map")
        return [(v, "") for v in compare]
    return [(scenario, v) if "=" in v or not is_scenario(v) else (v, "") for v in compare]

@main.command("batch")
@click.option("--scenario", help="A shipped scenario name or a scenario file.")
@click.option("--runs", type=click.IntRange(min=1), required=True)
@click.option("--seed", type=_SEED, default=0, show_default=True, help="Run i uses a seed derived from (SEED, i).")
@click.option("--workers", type=click.IntRange(min=1), help="Local worker processes (default: all cores).")
@click.option("--dask", "dask_address", metavar="tcp://HOST:8786", help="Run on this Dask scheduler instead.")
@click.option("--compare", nargs=2, metavar="A B",
              help="Two scenarios, or two variants KEY=VALUE[,...] of --scenario (values as in the file: "
                   "duration=10 min, robot.start=home; docs/formats.md), side by side.")
@click.option("--json", "as_json", is_flag=True)
@_reports_errors
def batch_cmd(scenario: str | None, runs: int, seed: int, workers: int | None, dask_address: str | None,
              compare: tuple[str, str] | None, as_json: bool) -> None:
    """Many seeded runs of a scenario, and their table of outcomes."""
    import json

    from missionctl.batch import Comparison, prepare_variants, run_batch
    from missionctl.batch.tables import batch_table, comparison_table, progress_bar

    if not scenario and not compare:
        raise click.UsageError("give --scenario, or --compare A B")
    variants = _variants(scenario, compare)
    tables = []
    with signals_unwind():  # SIGTERM, SIGHUP: the workers are ended on the way out, as on Ctrl-C
        prepare_variants(variants)
        for name, overrides in variants:
            with progress_bar(runs, f"{name} {overrides}".strip(), enabled=not as_json) as advance:
                tables.append(run_batch(name, runs, seed, workers=workers, dask=dask_address, overrides=overrides,
                                        progress=advance))
    if compare:
        result = Comparison(*tables)
        if as_json:
            click.echo(json.dumps(result.json(), indent=2))
        else:
            comparison_table(result, [f"{n} {o}".strip() for n, o in variants])
    elif as_json:
        click.echo(json.dumps(tables[0].json(), indent=2))
    else:
        batch_table(tables[0])
