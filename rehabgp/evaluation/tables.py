"""Plain-text tables in the paper's layout."""
from __future__ import annotations

from typing import Sequence

__all__ = ["format_table"]


def format_table(header: Sequence[str], rows: Sequence[Sequence[object]], title: str | None = None) -> str:
    """A fixed-width table; floats get two decimals unless already formatted."""
    def cell(v: object) -> str:
        if isinstance(v, float):
            return f"{v:.2f}"
        return str(v)

    body = [[cell(v) for v in row] for row in rows]
    widths = [max(len(str(h)), *(len(r[i]) for r in body)) for i, h in enumerate(header)]
    line = "-" * (sum(widths) + 3 * (len(widths) - 1))
    out = []
    if title:
        out.append(title)
    out.append(line)
    out.append("   ".join(str(h).ljust(w) if i == 0 else str(h).rjust(w) for i, (h, w) in enumerate(zip(header, widths))))
    out.append(line)
    for r in body:
        out.append("   ".join(v.ljust(w) if i == 0 else v.rjust(w) for i, (v, w) in enumerate(zip(r, widths))))
    out.append(line)
    return "\n".join(out)
