"""Whole-number time scales: the one rule the emitter (`--time-scale`) and the planners'
rewriting of PDDL text (`planners.timescale`) both follow."""

from __future__ import annotations

import math
from typing import Iterable

MAX_SCALE = 10**6


def is_whole(x: float) -> bool:
    """Whole up to the rounding of a float product (a few units in the last place), not up
    to a share of its size: 379615223.32 is not whole, 1234567891.0000002 is."""
    return abs(x - round(x)) <= max(1e-9, 8 * math.ulp(x))


def smallest_scale(values: Iterable[float]) -> int | None:
    """The smallest power of ten up to MAX_SCALE that makes every value whole; None when
    none does."""
    values = list(values)
    n = 1
    while n <= MAX_SCALE:
        if all(is_whole(v * n) for v in values):
            return n
        n *= 10
    return None
