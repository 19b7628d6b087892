"""How a table cell shows a count, a share or a number: "–" where there is none."""

from __future__ import annotations

import math


def count_cell(value: int | None) -> str:
    """A count, or "–"."""
    return "–" if value is None else str(value)


def percent_cell(value: float | None) -> str:
    """A fraction in 0..1 as a percentage with one decimal, or "–"."""
    return "–" if value is None else f"{100.0 * value:.1f}"


def number_cell(value: float | None, digits: int) -> str:
    """A number with ``digits`` decimals, or "–" (also for NaN)."""
    return "–" if value is None or math.isnan(value) else f"{value:.{digits}f}"
