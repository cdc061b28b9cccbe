"""The form of the PDDL a planner reads, chosen in one place for `plan`, `validate` and
campaigns: partial joins for a planner that reads narrow predicates only (`max_arguments`),
a whole-number time scale for one that takes whole-number durations only. A site is
compiled in its form (`compile_for`); hand-written PDDL is scaled as text at run time
(`whole_number_copy`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import attrs

from gisdsl.emit.scale import MAX_SCALE
from gisdsl.planners.interface import Capabilities
from gisdsl.planners.timescale import read_time_scale, scale_pddl, whole_scale

if TYPE_CHECKING:
    from gisdsl.check import Site


@attrs.frozen
class Form:
    """The PDDL a planner reads: partial joins (`max_join`) and a whole-number time scale,
    each None when the planner takes the reference form."""

    max_join: int | None = None
    time_scale: int | None = None


def form_for(capabilities: Capabilities, scale: int | None) -> Form:
    """The form for a planner of these capabilities, given the scale that makes the site's
    durations whole (None or 1: they are whole already, or no planner needs it)."""
    whole = bool(getattr(capabilities, "whole_durations", False)) and bool(scale) and scale > 1
    return Form(getattr(capabilities, "max_join", None), scale if whole else None)


@attrs.frozen
class PlannerPddl:
    """A site compiled for one planner: the unscaled domain and problem of its form (what
    its plan is validated against) and, when its form is scaled, the copies it plans on."""

    form: Form
    domain: str
    problem: str
    scaled_domain: str | None = None
    scaled_problem: str | None = None


def compile_for(site: Site, capabilities: Capabilities, time_scale: int | None = None,
                published: bool = False) -> PlannerPddl:
    """The site's main problem in the form a planner of these capabilities reads;
    `time_scale` overrides the smallest scale that makes every duration whole; the
    floor-sound domain unless `published`."""
    from gisdsl.emit.pddl import compile_domain, compile_problem

    form = site_form(site, capabilities, time_scale)
    domain = compile_domain(site, max_join=form.max_join, published=published)
    problem = compile_problem(site, max_join=form.max_join, published=published)
    if form.time_scale is None:
        return PlannerPddl(form, domain, problem)
    return PlannerPddl(form, domain, problem,
                       compile_domain(site, form.time_scale, form.max_join, published),
                       compile_problem(site, time_scale=form.time_scale, max_join=form.max_join,
                                       published=published))


def site_form(site: Site, capabilities: Capabilities, time_scale: int | None = None) -> Form:
    """The form of a site's PDDL for a planner of these capabilities: the one choice, for
    `plan`, `validate` and campaigns. The scale is read from the model (ValueError when no
    scale makes the site's durations whole)."""
    scale = None
    if getattr(capabilities, "whole_durations", False):
        scale = time_scale or site_scale(site)
    return form_for(capabilities, scale)


def site_scale(site: Site) -> int:
    """The smallest scale that makes every duration of the site whole."""
    from gisdsl.emit.pddl import site_time_scale

    scale = site_time_scale(site)
    if scale is None:
        raise ValueError(f"no time scale up to {MAX_SCALE} makes every duration whole")
    return scale


def whole_number_copy(domain: str, problem: str, scaled_domain: str | None = None,
                      scaled_problem: str | None = None,
                      time_scale: int | None = None) -> tuple[str, str, int] | None:
    """The whole-number domain and problem a planner that takes whole durations only plans
    on, and their scale: the compiled copies when the task has them, else the texts scaled
    here (hand-written PDDL); None when they are whole already or already a scaled copy
    (plan and validate in its units). ValueError when no scale makes them whole."""
    if scaled_domain is not None and scaled_problem is not None:
        return scaled_domain, scaled_problem, time_scale or read_time_scale(scaled_domain) or 1
    if read_time_scale(domain) is not None:
        return None
    scale = time_scale or whole_scale(domain, problem)
    if scale == 1:
        return None
    return scale_pddl(domain, scale), scale_pddl(problem, scale), scale


__all__ = ["Form", "form_for", "PlannerPddl", "compile_for", "site_form", "site_scale",
           "whole_number_copy"]
