"""Terminal output (presentation only): rich tables of results."""

from chuteline.prints.summary import html_table, summary_rows, summary_table

__all__ = ["html_table", "summary_rows", "summary_table"]
