"""Transformations of the PDDL model: the time scale (every duration times N, written whole,
for planners that take whole-number durations only).

One rule for the compiler's models (a `DomainOutline` and the `Problem`s it emits) and for
hand-written files read by `emit.reader` (a `Domain` and its problems): the durations of the
actions and the values of the duration fluents (`travel_time`) are multiplied; a product that
is not whole is a `NotWhole` error, which the compiler words as a located diagnostic and the
planners' copy of a hand-written file as a ValueError.
"""

from __future__ import annotations

import attrs

from gisdsl.diagnostics import Diagnostic, GisError
from gisdsl.emit.document import (And, Comparison, Domain, DomainOutline, NumericFact, Problem,
                                  Section)
from gisdsl.emit.scale import MAX_SCALE, is_whole, smallest_scale

# Static numeric fluents used as durations: `(= (travel_time a b) 12.5)` in a problem's init.
DURATION_FLUENTS = ("travel_time",)


class NotWhole(ValueError):
    """A duration that the scale does not make whole."""

    def __init__(self, value: float, scale: int, what: str):
        self.value, self.scale, self.what = value, scale, what
        super().__init__(f"duration {value:g} x {scale} = {value * scale:g} is not a whole "
                         f"number; use a time scale of {smallest_scale([value]) or MAX_SCALE} or more")

    def diagnostic(self) -> GisError:
        """The compiler's wording (`--time-scale`), with the scale that would work."""
        from gisdsl.emit.printer import number

        return GisError([Diagnostic(
            "error", "time-scale", f"--time-scale {self.scale} turns the duration "
            f"{number(self.value)} of `{self.what}` into {number(self.value * self.scale)}, "
            "which is not a whole number",
            hint=f"use a time scale that is a multiple of {smallest_scale([self.value]) or MAX_SCALE}")])


def scaled_value(value: float, scale: int, what: str) -> float:
    product = value * scale
    if not is_whole(product):  # the rule of the hint's smallest_scale too
        raise NotWhole(value, scale, what)
    return float(round(product))


def scale_outline(outline: DomainOutline, scale: int | None) -> DomainOutline:
    """The compiler's domain with every duration times `scale` (None: as it is)."""
    if not scale:
        return outline
    durations = tuple((name, scaled_value(v, scale, name)) for name, v in outline.durations)
    return attrs.evolve(outline, durations=durations, time_scale=scale)


def scale_problem(problem: Problem, scale: int | None,
                  fluents: tuple[str, ...] = DURATION_FLUENTS) -> Problem:
    """A problem with the values of its duration fluents times `scale`, and the scale in its
    header."""
    if not scale:
        return problem
    names = frozenset(fluents)
    sections = []
    for section in problem.init:
        if any(type(f) is NumericFact for f in section.facts):
            section = Section(section.title, tuple(
                NumericFact(f.fluent, scaled_value(f.value, scale, "travel"))
                if type(f) is NumericFact and f.fluent.function in names else f
                for f in section.facts))
        sections.append(section)
    return attrs.evolve(problem, init=tuple(sections), time_scale=scale)


def _scale_duration(expr, scale: int, action: str):
    if isinstance(expr, And):
        return And(tuple(_scale_duration(p, scale, action) for p in expr.parts))
    if isinstance(expr, Comparison) and expr.left == "?duration" \
            and isinstance(expr.right, float | int):
        return Comparison(expr.op, "?duration", scaled_value(expr.right, scale, action))
    return expr


def scale_domain(domain: Domain, scale: int | None) -> Domain:
    """A domain that was read, with the literal durations of its actions (`(= ?duration 5)`,
    and the bounds `(<= ?duration 5)`) times `scale`."""
    if not scale:
        return domain
    actions = tuple(attrs.evolve(a, duration=_scale_duration(a.duration, scale, a.name))
                    for a in domain.actions)
    return attrs.evolve(domain, actions=actions, time_scale=scale)


def scale_time(model, scale: int | None, fluents: tuple[str, ...] = DURATION_FLUENTS):
    """Any model (a `Problem`, a `Domain`, the compiler's `DomainOutline`) with every
    duration times `scale`; `NotWhole` when one does not become whole."""
    if isinstance(model, Problem):
        return scale_problem(model, scale, fluents)
    if isinstance(model, Domain):
        return scale_domain(model, scale)
    if isinstance(model, DomainOutline):
        return scale_outline(model, scale)
    raise TypeError(f"cannot scale {type(model).__name__}: not a PDDL model")


def literal_durations(domain: Domain | None = None, problem: Problem | None = None,
                      fluents: tuple[str, ...] = DURATION_FLUENTS) -> list[float]:
    """Every literal duration of the actions and every value of a duration fluent."""
    found: list[float] = []

    def walk(expr):
        if isinstance(expr, And):
            for p in expr.parts:
                walk(p)
        elif isinstance(expr, Comparison) and expr.left == "?duration" \
                and isinstance(expr.right, float | int):
            found.append(float(expr.right))

    for action in domain.actions if domain is not None else ():
        walk(action.duration)
    if problem is not None:
        found += [f.value for f in problem.init_facts()
                  if type(f) is NumericFact and f.fluent.function in fluents]
    return found


__all__ = ["DURATION_FLUENTS", "NotWhole", "scaled_value", "scale_outline", "scale_problem",
           "scale_domain", "scale_time", "literal_durations"]
