"""Terminal output (presentation only): rich tables of results.

The table builders are imported when first used, so ``chuteline.prints.console`` (the command
line's consoles) can be imported without the results module and xarray.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from chuteline.prints.summary import html_table, summary_rows, summary_table

__all__ = ["html_table", "summary_rows", "summary_table"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from chuteline.prints import summary

        return getattr(summary, name)
    raise AttributeError(f"module 'chuteline.prints' has no attribute {name!r}")
