"""Where the command line's output goes, and how much of it: the consoles, -q/-v, tables, progress.

Three consoles, shared by every command:

- :data:`out` (stdout): tables and "wrote ..." lines; silent with ``-q``;
- :data:`err` (stderr): warnings and errors; never silent;
- :data:`progress_console` (stderr): progress bars and status lines; silent with ``-q``.

A command's data on stdout (``query``'s JSON) is printed with ``print`` and never silenced.
``-v`` turns on chuteline's log messages at INFO (``-vv``: DEBUG) on stderr, with timings.

Tables fit the terminal (rich wraps their cells to its width); when stdout is not a terminal
(piped, redirected) :func:`print_table` writes them as plain text, one row a line, columns
separated by two spaces, so that they can be read by other programs.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table
from rich.text import Text

out = Console()
err = Console(stderr=True)
progress_console = Console(stderr=True)

_state = {"verbosity": 0}


def set_verbosity(level: int) -> None:
    """-1 quiet (no tables, no progress), 0 normal, 1 verbose (INFO logs), 2 debug."""
    _state["verbosity"] = level
    out.quiet = progress_console.quiet = level < 0
    log = logging.getLogger("chuteline")
    log.handlers = [h for h in log.handlers if not getattr(h, "_chuteline_cli", False)]
    if level > 0:
        handler = logging.StreamHandler()
        handler.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s"))
        handler._chuteline_cli = True  # type: ignore[attr-defined]
        log.addHandler(handler)
        log.setLevel(logging.DEBUG if level > 1 else logging.INFO)
    else:
        log.setLevel(logging.WARNING)


def verbosity() -> int:
    """The level :func:`set_verbosity` set (0 unless -q or -v was given)."""
    return _state["verbosity"]


def quiet() -> bool:
    """Whether -q was given."""
    return _state["verbosity"] < 0


def _plain(cell: object) -> str:
    if isinstance(cell, Text):
        return cell.plain
    if isinstance(cell, str):
        return Text.from_markup(cell).plain
    return str(cell)


def plain_table(table: Table) -> str:
    """A rich table as plain text: title, header and rows, columns aligned, separated by two spaces."""
    cols = [[_plain(c.header)] + [_plain(x) for x in c.cells] for c in table.columns]
    if not cols:
        return ""
    widths = [max(len(x) for x in col) for col in cols]
    right = [c.justify == "right" for c in table.columns]
    lines = []
    if table.title:
        lines.append(_plain(table.title))
    for i in range(len(cols[0])):
        cells = [col[i].rjust(w) if r else col[i].ljust(w) for col, w, r in zip(cols, widths, right, strict=True)]
        lines.append("  ".join(cells).rstrip())
    if table.caption:
        lines.append(_plain(table.caption))
    return "\n".join(lines)


def print_table(table: Table, console: Console | None = None) -> None:
    """Print a table on ``console`` (default :data:`out`): rich, fitted to the terminal, or plain text when piped."""
    c = out if console is None else console
    if c.quiet:
        return
    if c.is_terminal:
        c.print(table)
    else:
        print(plain_table(table), file=c.file, flush=True)


def say(message: str) -> None:
    """A line of information on :data:`out` (silent with -q); markup is not interpreted."""
    out.print(message, markup=False, highlight=False)


def progress_bar(columns: Iterable = (), enabled: bool = True) -> Progress:
    """A progress bar on :data:`progress_console` (silent with -q): description, bar, n/N, elapsed."""
    cols = tuple(columns) or (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
    )
    return Progress(*cols, console=progress_console, transient=False, disable=quiet() or not enabled)


__all__ = [
    "err",
    "out",
    "plain_table",
    "print_table",
    "progress_bar",
    "progress_console",
    "quiet",
    "say",
    "set_verbosity",
    "verbosity",
]
