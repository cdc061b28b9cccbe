"""The time scale: whole-number durations for planners that take no others (Aries).

A scaled copy of a domain and problem multiplies every duration by N and writes it as a
whole number, with the comment line `; gisdsl time-scale N` in both files. The compiler
emits such copies itself (`compile_domain(..., time_scale=N)`); the helpers here read the
comment, and scale hand-written PDDL the same way. A plan for the scaled copy is turned back
with `Plan.scaled(1 / N)` before it is reported and validated, so makespans compare across
planners.
"""

from __future__ import annotations

import math
import re

from gisdsl.emit.scale import MAX_SCALE, is_whole, smallest_scale

COMMENT = "; gisdsl time-scale {n}"

_COMMENT_RE = re.compile(r"^[ \t]*;[ \t]*gisdsl[ \t]+time-scale[ \t]+(\d+)[ \t]*$", re.MULTILINE)
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
# `(= ?duration 0.1)`, and the bounds of duration inequalities `(<= ?duration 5)`.
_DURATION_RE = re.compile(rf"(\(\s*(?:=|<=|>=)\s*\?duration\s+)({_NUMBER})(\s*\))", re.IGNORECASE)
# Static numeric fluents used as durations: `(= (travel_time a b) 12.5)` in a problem's init.
DURATION_FLUENTS = ("travel_time",)


def _fluent_re(fluents: tuple[str, ...]) -> re.Pattern | None:
    if not fluents:
        return None
    names = "|".join(re.escape(f) for f in fluents)
    return re.compile(rf"(\(\s*=\s*\(\s*(?:{names})(?:\s+[^()\s]+)*\s*\)\s+)({_NUMBER})(\s*\))",
                      re.IGNORECASE)


def read_time_scale(pddl_text: str) -> int | None:
    """N from a `; gisdsl time-scale N` comment line, None when the text has none."""
    m = _COMMENT_RE.search(pddl_text)
    return int(m.group(1)) if m else None


def durations(pddl_text: str, fluents: tuple[str, ...] = DURATION_FLUENTS) -> list[float]:
    """Every literal duration (and duration-fluent value) written in the text."""
    found = [float(m.group(2)) for m in _DURATION_RE.finditer(pddl_text)]
    fluent_re = _fluent_re(fluents)
    if fluent_re is not None:
        found += [float(m.group(2)) for m in fluent_re.finditer(pddl_text)]
    return found


def whole_scale(*pddl_texts: str, fluents: tuple[str, ...] = DURATION_FLUENTS) -> int:
    """The smallest power of ten that makes every duration in the texts a whole number."""
    scale = smallest_scale(v for text in pddl_texts for v in durations(text, fluents))
    if scale is not None:
        return scale
    raise ValueError(f"no time scale up to {MAX_SCALE} makes every duration whole")


def scale_pddl(pddl_text: str, n: int, fluents: tuple[str, ...] = DURATION_FLUENTS) -> str:
    """A copy of a domain or problem with every duration multiplied by `n`, written whole,
    and the `; gisdsl time-scale n` comment on top. ValueError if a duration stays fractional
    or the text is already scaled."""
    if not isinstance(n, int) or n < 1:
        raise ValueError(f"the time scale must be a whole number >= 1, not {n!r}")
    already = read_time_scale(pddl_text)
    if already is not None:
        if already == n:
            return pddl_text
        raise ValueError(f"the PDDL is already scaled by {already}")

    def times_n(m: re.Match) -> str:
        value = float(m.group(2)) * n
        if not math.isfinite(value) or not is_whole(value):
            raise ValueError(f"duration {m.group(2)} x {n} = {value:g} is not a whole number; "
                             f"use a time scale of {whole_scale(m.group(0))} or more")
        return f"{m.group(1)}{int(round(value))}{m.group(3)}"

    text = _DURATION_RE.sub(times_n, pddl_text)
    fluent_re = _fluent_re(fluents)
    if fluent_re is not None:
        text = fluent_re.sub(times_n, text)
    return COMMENT.format(n=n) + "\n" + text


__all__ = ["read_time_scale", "scale_pddl", "whole_scale", "durations", "COMMENT"]
