"""The live view: state, motivation bars with thresholds, pose and the last words said.

Shown only on a terminal (and not with ``--quiet``); it redraws at most ten
times a second of wall-clock time however fast the simulation runs.
"""

from __future__ import annotations

import time
from typing import Any

from missionctl.events import Event, Sample, Say, Transition


class LiveView:
    """A listener drawing the run with rich, as a context manager."""

    def __init__(self, title: str, thresholds: dict[str, set[float]], console: Any = None) -> None:
        from rich.console import Console
        from rich.live import Live

        self._console = console or Console(stderr=True)
        self._live = Live(console=self._console, refresh_per_second=10, transient=False)
        self._title = title
        self._thresholds = thresholds
        self._last_draw = 0.0
        self._sample: Sample | None = None
        self._said: list[str] = []
        self._state = ""
        self._t = 0.0

    def __enter__(self) -> LiveView:
        self._live.__enter__()
        return self

    def __exit__(self, *exc: Any) -> None:
        self._live.update(self._render())
        self._live.__exit__(*exc)

    def __call__(self, e: Event) -> None:
        self._t = e.t
        if isinstance(e, Sample):
            self._sample = e
            self._state = e.state
        elif isinstance(e, Transition):
            self._state = e.to
        elif isinstance(e, Say):
            self._said = (self._said + [f"{e.t:6.1f}s  {e.text}"])[-3:]
        now = time.monotonic()
        if now - self._last_draw >= 0.1 or e.type == "end":
            self._last_draw = now
            self._live.update(self._render())

    def _render(self) -> Any:
        from rich.panel import Panel
        from rich.table import Table

        table = Table.grid(padding=(0, 1))
        table.add_column(justify="right", style="bold")
        table.add_column()
        table.add_row("t", f"{self._t:7.1f} s")
        table.add_row("state", f"[cyan]{self._state}[/]")
        if self._sample is not None:
            x, y, th = self._sample.belief
            table.add_row("pose", f"x {x:6.2f}  y {y:6.2f}  heading {th * 57.29578:6.1f} deg")
            for name, value in self._sample.motivations.items():
                table.add_row(name, _bar(value, self._thresholds.get(name, set())))
        for line in self._said:
            table.add_row("said", f"[italic]{line}[/]")
        return Panel(table, title=self._title, expand=False)


def _bar(value: float, marks: set[float], width: int = 30) -> str:
    cells = []
    for i in range(width):
        x = (i + 0.5) / width
        mark = any(abs(x - m) < 0.5 / width for m in marks)
        cells.append("[red]|[/]" if mark else ("[green]█[/]" if x <= value else "[dim]·[/]"))
    return "".join(cells) + f" {value:4.2f}"
