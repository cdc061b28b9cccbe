"""Execute one temporal plan on the simulated floor as a partial order (simpy).

Each plan action is a simpy process. It waits for the events of the actions it depends on
(`plan_order`), then for the planned gap after the latest of them (an action that depends
on nothing starts at its planned time after the plan's origin); then it starts as soon as
its at-start conditions hold in the state and none of its agents is busy (the state is
re-checked whenever it changes). At its start its at-start effects apply; it lasts its
planned duration × its noise factor; at its end its over-all and at-end conditions are
checked and its at-end effects apply. A failing action runs in its failed form
(`failures.failed_form`) and shows its failure at its end.

When an action fails, the dispatcher starts nothing more: the actions in flight end (their
effects apply, a failure among them counts too), and the run re-plans from that quiescent
state, with no action half done. Re-planning while actions are in flight would hand the
planner a state in the middle of durative actions, which PDDL 2.1 cannot state (an at-end
effect still to come), and would let two plans command one agent at once. The price is
that agents idle while the last actions end, which is what a cautious floor does.

A plan can also stop with actions that never start: their conditions do not hold when their
predecessors are done (`blocked`). That cannot happen to a valid plan without failures;
the run then re-plans from the state reached, as after a failure.

Times are rounded to 1e-9 (as `Plan.scaled` rounds them), so an exact execution reproduces
the plan's times to the digit.
"""

from __future__ import annotations

from typing import Sequence

import attrs
import simpy

from gisdsl.planners.plans import PlanAction
from gisdsl.simulate.failures import Draw, failed_form
from gisdsl.simulate.plan_order import START, Dependency
from gisdsl.simulate.state import GroundAction, State
from gisdsl.simulate.trace import ExecutedAction

_DIGITS = 9


def _t(value: float) -> float:
    return round(value, _DIGITS)


@attrs.frozen
class Outcome:
    """What executing one plan did: the actions executed (in start order), whether one
    failed, whether some could never start, and when the floor became quiet."""

    executed: tuple[ExecutedAction, ...]
    failed: bool
    blocked: tuple[int, ...]  # plan indices that never started (without a failure)
    end: float
    violations: tuple[str, ...] = ()  # over-all / at-end conditions found unmet

    @property
    def complete(self) -> bool:
        return not self.failed and not self.blocked


def dispatch(state: State, plan: Sequence[PlanAction], ground: Sequence[GroundAction],
             order: Sequence[Sequence[Dependency]], draws: Sequence[Draw], origin: float,
             plan_index: int = 0) -> Outcome:
    """Execute `plan` from `state` (changed in place) starting at time `origin`."""
    env = simpy.Environment(initial_time=origin)
    n = len(plan)
    started = [env.event() for _ in range(n)]
    ended = [env.event() for _ in range(n)]
    start_at: list[float | None] = [None] * n
    end_at: list[float | None] = [None] * n
    busy: set[str] = set()
    records: list[tuple[float, int, ExecutedAction]] = []
    violations: list[str] = []
    flags = {"halt": False, "failed": False}
    changed = [env.event()]

    def notify() -> None:
        old, changed[0] = changed[0], env.event()
        old.succeed()

    def run(k: int):
        deps = order[k]
        for d in deps:
            yield started[d.before] if d.event == START else ended[d.before]
        if deps:
            earliest = max((start_at[d.before] if d.event == START else end_at[d.before]) + d.gap
                           for d in deps)
        else:
            earliest = origin + plan[k].start
        earliest = _t(earliest)
        if earliest > env.now:
            yield env.timeout(earliest - env.now)
        action = ground[k]
        while True:
            if flags["halt"]:
                return
            if not busy.intersection(action.agents) and not state.unmet(action.at_start):
                break
            yield changed[0]
        draw = draws[k]
        form = failed_form(action) if draw.fails else action
        start = max(earliest, _t(env.now))
        planned = plan[k].duration or 0.0
        duration = _t(planned * draw.factor)
        start_at[k] = start
        busy.update(action.agents)
        state.apply(form.start_effects)
        notify()
        started[k].succeed()
        end = _t(start + duration)
        if end > env.now:
            yield env.timeout(end - env.now)
        unmet = state.unmet(form.over_all + form.at_end)
        if unmet:
            violations.append(f"{action} at {end:g}: " + ", ".join(map(str, unmet)))
        state.apply(form.end_effects)
        busy.difference_update(action.agents)
        end_at[k] = end
        records.append((start, k, ExecutedAction(
            action.name, action.args, action.agents, plan_index, _t(origin + plan[k].start),
            planned, start, duration, failed=draw.fails)))
        if draw.fails:
            flags["halt"] = flags["failed"] = True
        notify()
        ended[k].succeed()

    for k in range(n):
        env.process(run(k))
    env.run()
    never = tuple(k for k in range(n) if start_at[k] is None)
    last = max((e for e in end_at if e is not None), default=origin)
    return Outcome(tuple(r for _, _, r in sorted(records, key=lambda r: (r[0], r[1]))),
                   flags["failed"], () if flags["failed"] else never, last, tuple(violations))


__all__ = ["Outcome", "dispatch"]
