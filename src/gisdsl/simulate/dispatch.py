"""Execute one temporal plan on the simulated floor as a partial order.

An action becomes ready when the events of the actions it depends on (`plan_order`) have
happened, at the planned gap after the latest of them (an action that depends on nothing
is ready at its planned time after the plan's origin); it starts as soon as it is ready,
its at-start conditions hold in the state and none of its agents is busy (a ready action
that cannot start is tried again whenever the state changes). At its start its at-start
effects apply; it lasts its planned duration × its noise factor, its over-all conditions
watched after every change; at its end its at-end conditions are checked and its at-end
effects apply. An unmet over-all or at-end condition is recorded (`Outcome.violations`;
the GPP domain has neither kind, so a violation there is a simulator bug, and the property
tests assert there is none). A failing action runs in
its failed form (`failures.failed_form`) and shows its failure at its end. At one instant
ends come before starts, then the order the events were scheduled in: deterministic.

The event loop is a heap of (time, end-or-start, sequence). A first version ran each action
as a simpy process; this loop does the same in as many lines, without one generator and
several events per action, and took a third of the time per plan (4.9 ms against 1.5 ms
for kairos' 70-action plan of the published site): the simulator's share of the planners'
time is what bench/simulate.py measures, and simpy's bookkeeping was most of it.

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

import heapq
from typing import Sequence

import attrs

from gisdsl.planners.plans import PlanAction
from gisdsl.simulate.failures import Draw, failed_form
from gisdsl.simulate.plan_order import END, START, Dependency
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
    n = len(plan)
    dependents: list[list[tuple[int, int, float]]] = [[] for _ in range(n)]
    missing = [len(deps) for deps in order]
    earliest = [_t(origin + a.start) if not order[k] else origin for k, a in enumerate(plan)]
    for k, deps in enumerate(order):
        for d in deps:
            dependents[d.before].append((k, d.event, d.gap))
    start_at: list[float | None] = [None] * n
    end_at: list[float | None] = [None] * n
    forms: list[GroundAction | None] = [None] * n
    busy: set[str] = set()
    waiting: list[int] = []  # ready by the order, their conditions not met yet
    watched: dict[int, GroundAction] = {}  # running, with over-all conditions
    records: list[tuple[float, int, ExecutedAction]] = []
    violations: list[str] = []
    failed = False
    queue: list[tuple[float, int, int, int]] = []  # (time, 0 end | 1 start, plan index, seq)
    seq = 0

    def push(time: float, kind: int, k: int) -> None:
        nonlocal seq
        heapq.heappush(queue, (time, kind, seq, k))
        seq += 1

    def happened(k: int, event: int, time: float) -> None:
        for j, needs, gap in dependents[k]:
            if needs == event:
                if time + gap > earliest[j]:
                    earliest[j] = time + gap
                missing[j] -= 1
                if missing[j] == 0:
                    push(_t(earliest[j]), 1, j)

    def try_start(k: int, now: float) -> bool:
        action = ground[k]
        if busy.intersection(action.agents) or state.unmet(action.at_start):
            return False
        draw = draws[k]
        form = forms[k] = failed_form(action) if draw.fails else action
        start_at[k] = now
        busy.update(action.agents)
        state.apply(form.start_effects)
        if form.over_all:
            watched[k] = form
        push(_t(now + _t((plan[k].duration or 0.0) * draw.factor)), 0, k)
        happened(k, START, now)
        return True

    def watch(now: float) -> None:
        """The over-all conditions of the running actions, after the state changed."""
        for k, form in list(watched.items()):
            unmet = state.unmet(form.over_all)
            if unmet:
                violations.append(f"{ground[k]} at {now:g}, over all: "
                                  + ", ".join(map(str, unmet)))
                del watched[k]  # said once

    for k in range(n):
        if missing[k] == 0:
            push(earliest[k], 1, k)
    while queue:
        now, kind, _, k = heapq.heappop(queue)
        if kind == 1:
            if failed:
                continue
            if not try_start(k, now):
                waiting.append(k)
            elif waiting:  # its start effects may let a waiting action start
                waiting = [j for j in waiting if not try_start(j, now)]
            if watched:
                watch(now)
            continue
        form = forms[k]
        watched.pop(k, None)
        unmet = state.unmet(form.at_end)
        if unmet:
            violations.append(f"{ground[k]} at {now:g}, at end: " + ", ".join(map(str, unmet)))
        state.apply(form.end_effects)
        busy.difference_update(form.agents)
        end_at[k] = now
        a, draw = plan[k], draws[k]
        records.append((start_at[k], k, ExecutedAction(
            form.name, form.args, form.agents, plan_index, _t(origin + a.start),
            a.duration or 0.0, start_at[k], _t(now - start_at[k]), failed=draw.fails)))
        failed = failed or draw.fails
        if not failed:
            happened(k, END, now)
            waiting = [j for j in waiting if not try_start(j, now)]  # the state changed
        if watched:
            watch(now)
    never = tuple(k for k in range(n) if start_at[k] is None)
    last = max((e for e in end_at if e is not None), default=origin)
    records.sort(key=lambda r: r[:2])  # by start, ties in plan order
    return Outcome(tuple(r[2] for r in records), failed, () if failed else never, last,
                   tuple(violations))


__all__ = ["Outcome", "dispatch"]
