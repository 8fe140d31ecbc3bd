"""A run's summary as rows of text: a rich table for the terminal, an HTML table for notebooks."""

from __future__ import annotations

import html

from rich.table import Table

from chuteline.results import Summary


def _fmt(v: float | None, unit: str, digits: int = 3) -> str:
    return "-" if v is None else f"{v:.{digits}f} {unit}".strip()


def summary_rows(s: Summary) -> list[tuple[str, str]]:
    """Key numbers of a run as (quantity, value with unit): events, snatch, strength checks."""
    return [
        ("extraction (line-stretch) time", _fmt(s.extraction_time_s, "s", 4)),
        ("dv at line stretch", _fmt(s.straightening_dv_m_s, "m/s", 2)),
        ("snatch load (bundle)", _fmt(s.snatch_load_N, "N", 0)),
        ("  closed form, massless damped spring", _fmt(s.snatch_closed_form_N, "N", 0)),
        ("  paper eq. 9 (for comparison)", _fmt(s.snatch_paper_eq9_N, "N", 0)),
        ("peak inflation tension", f"{s.peak_inflation_tension_N:.0f} N at {s.peak_inflation_time_s:.4f} s"),
        ("tapes broken", f"{s.tapes_broken} / {s.tapes_total}"),
        ("stagnated", "yes" if s.stagnated else "no"),
        ("stagnation time", _fmt(s.stagnation_time_s, "s", 4)),
        ("largest line strain", f"{100 * s.max_line_strain:.2f} %"),
        ("line strength margin", f"{s.line_strength_margin:+.2f}" if s.line_strength_margin is not None else "-"),
    ]


def summary_table(s: Summary, title: str = "") -> Table:
    """The rows of :func:`summary_rows` as a rich table."""
    t = Table(title=title or f"{s.model} model", show_header=True, header_style="bold")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    for r in summary_rows(s):
        t.add_row(*r)
    return t


def html_table(rows: list[tuple[str, str]], caption: str = "") -> str:
    """(quantity, value) rows as an HTML table (escaped), for notebooks' ``_repr_html_``."""
    cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    cell = "<td style='text-align:{}'>{}</td>"
    body = "".join(
        f"<tr>{cell.format('left', html.escape(q.strip()))}{cell.format('right', html.escape(v))}</tr>" for q, v in rows
    )
    return f"<table>{cap}<thead><tr><th>quantity</th><th>value</th></tr></thead><tbody>{body}</tbody></table>"
