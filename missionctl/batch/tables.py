"""Tables for people: a batch's outcomes and a comparison of two batches, drawn with rich."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from missionctl.batch import Comparison, Table, wilson


@contextmanager
def progress_bar(total: int, label: str, enabled: bool = True) -> Iterator[Callable[[Any], None]]:
    """A rich progress bar on stderr; yields the function to call once a run is done.

    Drawn when a run ends, not by rich's refresh thread: the batch forks its workers, and a thread caught
    mid-write to stderr at a fork would leave the worker a lock it never gets back."""
    if not enabled:
        yield lambda _row: None
        return
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  console=Console(stderr=True), transient=True, auto_refresh=False) as progress:
        task = progress.add_task(label, total=total)

        def advance(_row: Any) -> None:
            progress.advance(task)
            progress.refresh()

        progress.refresh()
        yield advance


def batch_table(t: Table) -> None:
    """The paper's kind of table: successes by outcome, failures by cause (dead reckoning, the timeout, or the
    mission's other outcomes by name), the success rate and its interval."""
    from rich.console import Console
    from rich.table import Table as RichTable

    console = Console()
    n = len(t.rows)
    table = RichTable(title=f"{t.scenario}: {n} runs, seed {t.seed}")
    table.add_column("outcome")
    table.add_column("runs", justify="right")
    table.add_column("share", justify="right")
    for outcome, count in t.won.items():
        table.add_row(f"success: {outcome}", str(count), f"{count / n:.0%}")
    for cause, count in t.failures.items():
        table.add_row(f"failure: {cause}", str(count), f"{count / n:.0%}")
    table.add_row("total", str(n), "100%", style="bold")
    console.print(table)
    lo, hi = wilson(t.successes, n)
    console.print(f"success rate {t.successes}/{n} = {t.success_rate:.0%}  (95 % Wilson interval {lo:.0%} .. {hi:.0%})")
    console.print("outcomes: " + ", ".join(f"{o} {k}" for o, k in t.outcomes.items()))


def comparison_table(c: Comparison, labels: list[str]) -> None:
    """Two batches side by side, with the difference in success rate and whether it is significant."""
    from rich.console import Console
    from rich.table import Table as RichTable

    console = Console()
    table = RichTable(title="comparison")
    table.add_column("")
    for label in labels:
        table.add_column(label, justify="right")
    won = (c.a.won, c.b.won)
    for outcome in dict.fromkeys([*won[0], *won[1]]):
        table.add_row(f"success: {outcome}", *(str(w.get(outcome, 0)) for w in won))
    for cause in sorted(set(c.a.failures) | set(c.b.failures)):
        table.add_row(f"failure: {cause}", str(c.a.failures.get(cause, 0)), str(c.b.failures.get(cause, 0)))
    for name, side in (("success rate", lambda t: f"{t.success_rate:.0%}"),
                       ("95 % interval", lambda t: "{:.0%} .. {:.0%}".format(*wilson(t.successes, len(t.rows))))):
        table.add_row(name, side(c.a), side(c.b))
    console.print(table)
    verdict = "significant" if c.significant else "not significant"
    console.print(f"difference {c.difference:+.0%} (two-proportion z-test p = {c.p_value:.3g}: {verdict} at 5 %)")
