"""Formatting shared by the tables and the findings."""

from __future__ import annotations

import math


def value_text(value) -> str:
    return f"{value:g}" if isinstance(value, (int, float)) else str(value)


def md_row(*texts: str) -> str:
    """A markdown table row; labels such as "|z|" must not split cells."""
    return "| " + " | ".join(t.replace("|", "\\|") for t in texts) + " |"


def number(x: float, digits: int = 1) -> str:
    return f"{x:.{digits}f}" if math.isfinite(x) else "n/a"
