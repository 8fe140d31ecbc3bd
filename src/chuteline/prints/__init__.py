"""Terminal output (presentation only): rich tables of results."""

from chuteline.prints.summary import summary_table

__all__ = ["summary_table"]
