"""How REPRODUCTION.md writes numbers: one home for the report's tables and its summary."""

from __future__ import annotations

import math


def fmt(v: float | None, digits: int = 1) -> str:
    """A number with ``digits`` decimals; "-" for none (None or NaN).  ``digits=0`` (episodes): a
    whole number as such, a mean over seeds with its decimal (41 vs 41.2)."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if digits == 0:
        return f"{v:.0f}" if float(v).is_integer() else f"{v:.1f}"
    return f"{v:.{digits}f}"


def pct(v: float | None) -> str:
    """A share as a whole percentage; "-" for none."""
    return "-" if v is None else f"{100 * v:.0f}%"
