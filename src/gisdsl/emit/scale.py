"""Whole-number time scales: the one rule the emitter (`--time-scale`) and the planners'
rewriting of PDDL text (`planners.timescale`) both follow."""

from __future__ import annotations

from typing import Iterable

MAX_SCALE = 10**6


def is_whole(x: float) -> bool:
    return abs(x - round(x)) <= 1e-9 * max(1.0, abs(x))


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
