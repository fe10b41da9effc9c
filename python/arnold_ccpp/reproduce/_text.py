"""How the study writes numbers and tables in Markdown."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any


def pct(frac: float) -> str:
    """A fraction as a percentage with two decimals."""
    return f"{100.0 * frac:.2f}"


def table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """A Markdown table."""
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def pt(p: Sequence[float], digits: int = 2) -> str:
    """A point ``(x, y)``."""
    return f"({p[0]:.{digits}f}, {p[1]:.{digits}f})"


def span(values: Sequence[float]) -> str:
    """The range of percentages, or one value if they agree to two decimals."""
    lo, hi = pct(min(values)), pct(max(values))
    return lo if lo == hi else f"{lo}–{hi}"


def fmt_n(n: int | None) -> str:
    """An iteration count, or a dash for none."""
    return "—" if n is None else str(n)


def fmt_corr(c: float | None) -> str:
    """A correlation, or a dash when undefined."""
    return "—" if c is None else f"{c:+.2f}"
