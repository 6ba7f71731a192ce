"""Plain-text tables in the paper's layout."""
from __future__ import annotations

from typing import Sequence

__all__ = ["format_table"]


def format_table(header: Sequence[str], rows: Sequence[Sequence[object]], title: str | None = None) -> str:
    """A fixed-width table; floats get two decimals unless already formatted.

    The first column and the columns of text (no number in them) are left-aligned, numbers
    right-aligned; a table without rows is its header.
    """
    def cell(v: object) -> str:
        if isinstance(v, float):
            return f"{v:.2f}"
        return str(v)

    body = [[cell(v) for v in row] for row in rows]
    widths = [max([len(str(h))] + [len(r[i]) for r in body]) for i, h in enumerate(header)]
    text = [i == 0 or (bool(rows) and all(isinstance(r[i], str) and not _numeric(r[i]) for r in rows))
            for i in range(len(header))]

    def line_of(values: Sequence[str]) -> str:
        return "   ".join(v.ljust(w) if left else v.rjust(w) for v, w, left in zip(values, widths, text)).rstrip()

    rule = "-" * (sum(widths) + 3 * (len(widths) - 1))
    out = [title] if title else []
    out += [rule, line_of([str(h) for h in header]), rule]
    out += [line_of(r) for r in body]
    out.append(rule)
    return "\n".join(out)


def _numeric(text: str) -> bool:
    if text == "-":  # a missing number
        return True
    try:
        float(text)
    except ValueError:
        return False
    return True
