"""Terminal output: plain tables when piped, -q and -v levels."""

from __future__ import annotations

import io
import logging

from rich.console import Console
from rich.table import Table

from chuteline.prints import console as C


def _table() -> Table:
    t = Table(title="[bold]runs[/bold]", caption="2 runs")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    t.add_row("snatch load", "[red]2793 N[/red]")
    t.add_row("dv", "25.94 m/s")
    return t


def test_plain_table_aligns_columns_and_drops_markup():
    lines = C.plain_table(_table()).splitlines()
    assert lines == [
        "runs",
        "quantity         value",
        "snatch load     2793 N",
        "dv           25.94 m/s",
        "2 runs",
    ]


def test_print_table_is_plain_on_a_pipe_and_rich_on_a_terminal():
    pipe = Console(file=io.StringIO())
    C.print_table(_table(), pipe)
    assert "│" not in pipe.file.getvalue() and "snatch load     2793 N" in pipe.file.getvalue()
    term = Console(file=io.StringIO(), force_terminal=True, width=60)
    C.print_table(_table(), term)
    assert "│" in term.file.getvalue() or "┃" in term.file.getvalue()


def test_verbosity_levels():
    try:
        C.set_verbosity(-1)
        assert C.quiet() and C.out.quiet and C.progress_console.quiet and not C.err.quiet
        C.set_verbosity(2)
        assert not C.quiet() and logging.getLogger("chuteline").level == logging.DEBUG
        C.set_verbosity(1)
        assert logging.getLogger("chuteline").level == logging.INFO
        assert sum(getattr(h, "_chuteline_cli", False) for h in logging.getLogger("chuteline").handlers) == 1
    finally:
        C.set_verbosity(0)
    assert logging.getLogger("chuteline").level == logging.WARNING and not C.out.quiet
