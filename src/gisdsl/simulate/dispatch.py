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
import itertools
from typing import Callable, Sequence

import attrs

from gisdsl.order.plan_order import END, START, Dependency
from gisdsl.planners.plans import PlanAction
from gisdsl.simulate.failures import Draw, failed_form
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


# ---- what the floor does as an action starts, runs and ends (both dispatchers) -----------

def begin(state: State, busy: set, action: GroundAction, draw: Draw) -> GroundAction | None:
    """An action starts once its agents are free and its at-start conditions hold: its
    agents become busy and its start effects apply. Its form as it runs (the failed one when
    its draw fails); None, and nothing changed, when it cannot start now."""
    if busy.intersection(action.agents) or state.unmet(action.at_start):
        return None
    form = failed_form(action) if draw.fails else action
    busy.update(action.agents)
    state.apply(form.start_effects)
    return form


def finish(state: State, busy: set, form: GroundAction, name, now: float,
           violations: list) -> None:
    """An action ends: an at-end condition that does not hold is a violation (said with its
    `name`), its end effects apply and its agents are free."""
    unmet = state.unmet(form.at_end)
    if unmet:
        violations.append(f"{name} at {now:g}, at end: " + ", ".join(map(str, unmet)))
    state.apply(form.end_effects)
    busy.difference_update(form.agents)


def check_over_all(state: State, watched: dict, name_of: Callable[[int], object], now: float,
                   violations: list) -> None:
    """The over-all conditions of the running actions `watched` (index: form), after the
    state changed: one that does not hold is a violation, said once."""
    for k, form in list(watched.items()):
        unmet = state.unmet(form.over_all)
        if unmet:
            violations.append(f"{name_of(k)} at {now:g}, over all: "
                              + ", ".join(map(str, unmet)))
            del watched[k]


def dispatch(state: State, plan: Sequence[PlanAction], ground: Sequence[GroundAction],
             order: Sequence[Sequence[Dependency]], draws: Sequence[Draw], origin: float,
             plan_index: int = 0) -> Outcome:
    """Execute `plan` from `state` (changed in place) starting at time `origin`."""
    floor = Floor(state, plan, ground, order, draws, origin, plan_index)
    queue, pop, start, end = floor.queue, heapq.heappop, floor.start, floor.end
    while queue:
        now, kind, _, k = pop(queue)
        if kind == 1:
            start(k, now)
        else:
            end(k, now)
    return floor.outcome()


class Floor:
    """The floor while one plan executes: the event queue, what each action waits for,
    the busy agents, the running actions. One object, so that each kind of event is its own
    short method; slots keep its attribute reads about as fast as the closures it replaced
    (bench/simulate.py)."""

    __slots__ = ("state", "plan", "ground", "draws", "origin", "plan_index", "dependents",
                 "missing", "earliest", "start_at", "end_at", "forms", "busy", "waiting",
                 "watched", "records", "violations", "failed", "queue", "seq")

    def __init__(self, state: State, plan: Sequence[PlanAction],
                 ground: Sequence[GroundAction], order: Sequence[Sequence[Dependency]],
                 draws: Sequence[Draw], origin: float, plan_index: int) -> None:
        n = len(plan)
        self.state, self.plan, self.ground, self.draws = state, plan, ground, draws
        self.origin, self.plan_index = origin, plan_index
        self.dependents: list[list[tuple[int, int, float]]] = [[] for _ in range(n)]
        for k, deps in enumerate(order):
            for d in deps:
                self.dependents[d.before].append((k, d.event, d.gap))
        self.missing = [len(deps) for deps in order]
        self.earliest = [_t(origin + a.start) if not order[k] else origin
                         for k, a in enumerate(plan)]
        self.start_at: list[float | None] = [None] * n
        self.end_at: list[float | None] = [None] * n
        self.forms: list[GroundAction | None] = [None] * n
        self.busy: set[str] = set()
        self.waiting: list[int] = []  # ready by the order, their conditions not met yet
        self.watched: dict[int, GroundAction] = {}  # running, with over-all conditions
        self.records: list[tuple[float, int, ExecutedAction]] = []
        self.violations: list[str] = []
        self.failed = False
        self.queue: list[tuple[float, int, int, int]] = []  # (time, 0 end | 1 start, seq, k)
        self.seq = itertools.count()
        for k in range(n):
            if self.missing[k] == 0:
                self.push(self.earliest[k], 1, k)

    def push(self, time: float, kind: int, k: int) -> None:
        heapq.heappush(self.queue, (time, kind, next(self.seq), k))

    def happened(self, k: int, event: int, time: float) -> None:
        """An event of action `k`: the actions that wait for it may become ready."""
        earliest, missing = self.earliest, self.missing
        for j, needs, gap in self.dependents[k]:
            if needs == event:
                if time + gap > earliest[j]:
                    earliest[j] = time + gap
                missing[j] -= 1
                if missing[j] == 0:
                    self.push(_t(earliest[j]), 1, j)

    def try_start(self, k: int, now: float) -> bool:
        """Start action `k` if its agents are free and its at-start conditions hold."""
        draw = self.draws[k]
        form = begin(self.state, self.busy, self.ground[k], draw)
        if form is None:
            return False
        self.forms[k] = form
        self.start_at[k] = now
        if form.over_all:
            self.watched[k] = form
        self.push(_t(now + _t((self.plan[k].duration or 0.0) * draw.factor)), 0, k)
        self.happened(k, START, now)
        return True

    def start(self, k: int, now: float) -> None:
        """Action `k` is ready by the order: it starts, or waits for the state to change."""
        if self.failed:
            return
        if not self.try_start(k, now):
            self.waiting.append(k)
        elif self.waiting:  # its start effects may let a waiting action start
            self.waiting = [j for j in self.waiting if not self.try_start(j, now)]
        if self.watched:
            self.watch(now)

    def end(self, k: int, now: float) -> None:
        """Action `k` ends: its at-end effects apply, its agents are free, it is recorded."""
        form = self.forms[k]
        self.watched.pop(k, None)
        finish(self.state, self.busy, form, self.ground[k], now, self.violations)
        self.end_at[k] = now
        a, draw, start_at = self.plan[k], self.draws[k], self.start_at[k]
        self.records.append((start_at, k, ExecutedAction(
            form.name, form.args, form.agents, self.plan_index, _t(self.origin + a.start),
            a.duration or 0.0, start_at, _t(now - start_at), failed=draw.fails,
            overrun=draw.overrun)))
        self.failed = self.failed or draw.fails
        if not self.failed:
            self.happened(k, END, now)
            self.waiting = [j for j in self.waiting if not self.try_start(j, now)]
        if self.watched:
            self.watch(now)

    def watch(self, now: float) -> None:
        """The over-all conditions of the running actions, after the state changed."""
        check_over_all(self.state, self.watched, self.ground.__getitem__, now, self.violations)

    def outcome(self) -> Outcome:
        """What the plan did, once the queue is empty."""
        n = len(self.plan)
        never = tuple(k for k in range(n) if self.start_at[k] is None)
        last = max((e for e in self.end_at if e is not None), default=self.origin)
        records = sorted(self.records, key=lambda r: r[:2])  # by start, ties in plan order
        return Outcome(tuple(r[2] for r in records), self.failed,
                       () if self.failed else never, last, tuple(self.violations))


__all__ = ["Outcome", "Floor", "dispatch", "begin", "finish", "check_over_all"]
