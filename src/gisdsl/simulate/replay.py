"""An executed trace checked against PDDL: as a plan VAL reads, and replayed on a state.

VAL checks a plan against its domain, and the GPP domain fixes every action's duration
(`(= ?duration d)`): an executed trace with noisy durations cannot satisfy it literally.
So a trace is validated against the domain with only its duration constraints relaxed to
`(>= ?duration 0)` (`relax_durations`, a transformation of the read domain, printed by
`emit.printer.print_domain`): every condition, effect and mutex check of VAL still applies,
at the actual times.

`replay` re-runs the executed actions' events in time order on a state, independently of
the dispatcher, and lists every at-start condition that did not hold when its action
started and every agent that was doing two things at once.
"""

from __future__ import annotations

from typing import Iterable, Sequence

import attrs

from gisdsl.emit.document import Comparison, Domain
from gisdsl.planners.plans import Plan, PlanAction
from gisdsl.simulate.failures import failed_form
from gisdsl.simulate.state import GroundAction, State
from gisdsl.simulate.trace import ExecutedAction


def relax_durations(domain: Domain) -> Domain:
    """The domain with every action's duration constraint replaced by `(>= ?duration 0)`."""
    relaxed = Comparison(">=", "?duration", 0.0)
    return attrs.evolve(domain, actions=tuple(attrs.evolve(a, duration=relaxed)
                                              for a in domain.actions))


def executed_plan(executed: Iterable[ExecutedAction], planned_durations: bool = False) -> Plan:
    """The executed actions as a plan at their actual starts, with their actual durations
    (or the planned ones)."""
    return Plan(tuple(PlanAction(a.start, a.name, a.args,
                                 a.planned_duration if planned_durations else a.duration)
                      for a in executed))


def replay(state: State, executed: Sequence[ExecutedAction],
           ground: Sequence[GroundAction]) -> list[str]:
    """Apply the trace's start and end events in time order (ends first at one instant) to
    `state` (changed in place); each problem found, one line each (empty: sound)."""
    problems: list[str] = []
    events = sorted([(a.end, 0, k) for k, a in enumerate(executed)]
                    + [(a.start, 1, k) for k, a in enumerate(executed)])
    busy: dict[str, int] = {}
    for time, kind, k in events:
        a = executed[k]
        form = failed_form(ground[k]) if a.failed else ground[k]
        if kind == 1:
            unmet = state.unmet(form.at_start)
            if unmet:
                problems.append(f"{form} started at {time:g} without "
                                + ", ".join(map(str, unmet)))
            for agent in form.agents:
                if agent in busy:
                    problems.append(f"{agent} started {form} at {time:g} while doing "
                                    f"{ground[busy[agent]]}")
                busy[agent] = k
            state.apply(form.start_effects)
        else:
            state.apply(form.end_effects)
            for agent in form.agents:
                if busy.get(agent) == k:
                    del busy[agent]
    return problems


__all__ = ["relax_durations", "executed_plan", "replay"]
