"""The ``missionctl`` command line: thin click commands over the library.

Each command parses its options, calls one library function and maps errors
to exit codes (0 ok, 1 bad input, 2 usage, 3 robot failure). Heavy modules
(numpy, shapely, matplotlib) are imported inside the commands that use them,
so ``missionctl --help`` starts fast.
"""

from __future__ import annotations

import functools
import sys
from pathlib import Path
from typing import Any, Callable

import click

from missionctl import __version__
from missionctl.diagnostics import BadInput, RobotFailure


def _reports_errors(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Turn library errors into messages and exit codes, never tracebacks."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except BadInput as e:
            for d in e.diagnostics:
                click.echo(d.render(), err=True)
            n = sum(d.is_error for d in e.diagnostics)
            if n > 1:
                click.echo(f"{n} errors", err=True)
            sys.exit(1)
        except RobotFailure as e:
            click.echo(f"robot failure: {e}", err=True)
            sys.exit(3)

    return wrapper


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="missionctl")
def main() -> None:
    """Motivated, behavior-based robot missions (Stoytchev & Arkin, 2004).

    Missions are written in a CDL-style language, compiled to an FSA, and run
    against the built-in simulator or a Nomad 200.
    """


_lib_option = click.option(
    "--lib", "libs", multiple=True, type=click.Path(file_okay=False, path_type=Path),
    help="Extra folder to search for imports (after the importing file's folder).",
)
_map_option = click.option(
    "--map", "map_path", type=click.Path(dir_okay=False, path_type=Path),
    help="Floor plan (YAML): checks place names and expands planned legs.",
)


@main.command("compile")
@click.argument("mission", type=click.Path(dir_okay=False, path_type=Path))
@_map_option
@_lib_option
@click.option("--format", "fmt", type=click.Choice(["text", "json", "dot", "mermaid"]), default="text",
              show_default=True)
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), help="Write here, not stdout.")
@_reports_errors
def compile_cmd(mission: Path, map_path: Path | None, libs: tuple[Path, ...], fmt: str, output: Path | None) -> None:
    """Compile MISSION to its FSA (text, json, dot or mermaid)."""
    raise click.UsageError("compile is not implemented yet")


@main.command("check")
@click.argument("mission", type=click.Path(dir_okay=False, path_type=Path))
@_map_option
@_lib_option
@_reports_errors
def check_cmd(mission: Path, map_path: Path | None, libs: tuple[Path, ...]) -> None:
    """Report the errors and warnings of MISSION, nothing else."""
    raise click.UsageError("check is not implemented yet")


@main.command("plan")
@click.option("--map", "map_path", required=True, type=click.Path(dir_okay=False, path_type=Path))
@click.option("--from", "start", required=True, help="A place of the map or x,y in metres.")
@click.option("--to", "goal", required=True, help="A place of the map or x,y in metres.")
@click.option("--json", "as_json", is_flag=True, help="Print the plan as JSON.")
@click.option("--plot", type=click.Path(dir_okay=False, path_type=Path), help="Draw map, regions, graph and path.")
@_reports_errors
def plan_cmd(map_path: Path, start: str, goal: str, as_json: bool, plot: Path | None) -> None:
    """Plan a path between two places of a floor plan."""
    raise click.UsageError("plan is not implemented yet")


@main.command("sim")
@click.option("--scenario", required=True, help="A shipped scenario name or a scenario file.")
@click.option("--seed", type=int, help="Overrides the scenario's seed.")
@click.option("--log", "log_path", type=click.Path(dir_okay=False, path_type=Path), help="JSONL event log.")
@click.option("--plot", type=click.Path(dir_okay=False, path_type=Path), help="Motivations over time (Fig. 7).")
@click.option("--trajectory", type=click.Path(dir_okay=False, path_type=Path), help="Map and paths (Fig. 3).")
@click.option("--json", "as_json", is_flag=True, help="Print the run's summary as JSON.")
@click.option("--quiet", is_flag=True, help="No live view.")
@click.option("--realtime", is_flag=True, help="Run at wall-clock speed.")
@_reports_errors
def sim_cmd(scenario: str, seed: int | None, log_path: Path | None, plot: Path | None, trajectory: Path | None,
            as_json: bool, quiet: bool, realtime: bool) -> None:
    """Run a scenario's mission in the built-in simulator."""
    raise click.UsageError("sim is not implemented yet")


@main.command("run")
@click.option("--robot", type=click.Choice(["nomad"]), required=True)
@click.option("--port", required=True, help="pyserial URL: /dev/ttyUSB0, socket://host:65001, loop://")
@click.option("--baud", type=int, default=38400, show_default=True)
@click.option("--map", "map_path", required=True, type=click.Path(dir_okay=False, path_type=Path))
@click.option("--start", default="home", show_default=True, help="PLACE or x,y,heading_deg")
@click.argument("mission", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--log", "log_path", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--events", "events_path", type=click.Path(dir_okay=False, path_type=Path),
              help="Scripted operator commands instead of the terminal.")
@_reports_errors
def run_cmd(robot: str, port: str, baud: int, map_path: Path, start: str, mission: Path,
            log_path: Path | None, events_path: Path | None) -> None:
    """Run MISSION on a real Nomad 200."""
    raise click.UsageError("run is not implemented yet")


@main.command("nomad-sim")
@click.option("--pty", "use_pty", is_flag=True, help="Serve on a pseudo-terminal (default).")
@click.option("--listen", help="Serve on HOST:PORT instead.")
@click.option("--scenario", default="helpers", show_default=True)
@_reports_errors
def nomad_sim_cmd(use_pty: bool, listen: str | None, scenario: str) -> None:
    """A software Nomad 200 speaking Ndirect, its body moved by the simulator."""
    raise click.UsageError("nomad-sim is not implemented yet")


@main.command("batch")
@click.option("--scenario", help="A shipped scenario name or a scenario file.")
@click.option("--runs", type=click.IntRange(min=1), required=True)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--workers", type=click.IntRange(min=1))
@click.option("--json", "as_json", is_flag=True)
@_reports_errors
def batch_cmd(scenario: str | None, runs: int, seed: int, workers: int | None, as_json: bool) -> None:
    """Many seeded runs of a scenario, and their table of outcomes."""
    raise click.UsageError("batch is not implemented yet")
