"""Smooth re-planning: the floor goes on while the planner re-plans (`--replan smooth`).

In the blocking mode (`dispatch`) a failure stops the whole floor: nothing more starts, the
actions in flight end, and the re-plan starts from that quiet state. Here, as in PlanSys2's
smooth re-planning, a failure stops only what depends on it:

- **What stops.** The actions of the plans on the floor that wait for the failed action's
  end (`plan_order`), and, transitively, those that wait for them, never start (they are
  *cancelled*). Every other action goes on: the ones running, and the ones not started yet
  that do not depend on the failure (an agent the failure does not touch keeps working
  through its part of the plan).
- **The re-plan's state.** The planner is called at the failure, with the actions that go
  on (*survivors*) still to finish. PDDL 2.1 has no timed initial literals, and the
  planners differ on them (a one-action probe with a TIL, `gisdsl plan`, December 2026:
  kairos, Aries, POPF and OPTIC solve it; TFD's translator refuses the requirement;
  NextFLAP starts the action at the literal's instant, which VAL rejects; LPG-td
  crashed), so the effects still to come are not stated as TILs: the re-plan's initial
  state is the state at the failure with every survivor's effects still to come applied,
  in the plans' order (each survivor completed as planned: the floor cannot know that one
  of them will fail too). The planner plans from where the survivors will leave the floor.
- **The re-plan on the floor.** Its actions join the survivors on the floor: each action of
  the new plan waits for the end of every survivor it interacts with (an agent or a thing
  or pose in common, or a fact one of them reads or changes that the other changes), at
  its planned start when nothing of its own plan orders it (the re-plan's time 0 is when
  the survivors are done), at once otherwise; within its plan the order is `plan_order`'s.
  So the planner's assumption holds on the floor: whatever a re-planned action relies on of
  a survivor has happened when it starts. A survivor that fails after all triggers the
  next re-plan, and the re-planned actions that waited for it are cancelled like any
  dependent.

A plan that blocks (actions whose conditions never hold) re-plans from the quiet state, as
in the blocking mode. Times are rounded as the dispatcher rounds them; at one instant ends
come before starts, then the order events were scheduled in: deterministic.
"""

from __future__ import annotations

import heapq
import itertools
from typing import Sequence

from gisdsl.planners.plans import PlanAction
from gisdsl.simulate.dispatch import _t, begin, check_over_all, finish
from gisdsl.simulate.failures import Draw
from gisdsl.order.plan_order import END, START, Dependency
from gisdsl.simulate.state import GroundAction, State
from gisdsl.simulate.trace import ExecutedAction


class _Action:
    """One action on the floor, of whichever plan: what it waits for and what it did."""

    __slots__ = ("plan", "ground", "draw", "plan_index", "origin", "needs", "missing",
                 "earliest", "start_at", "end_at", "form", "cancelled")

    def __init__(self, plan: PlanAction, ground: GroundAction, draw: Draw, plan_index: int,
                 origin: float) -> None:
        self.plan, self.ground, self.draw = plan, ground, draw
        self.plan_index, self.origin = plan_index, origin
        self.needs: list[tuple[int, int, float]] = []  # (action, event, gap)
        self.missing = 0
        self.earliest = origin
        self.start_at: float | None = None
        self.end_at: float | None = None
        self.form: GroundAction | None = None
        self.cancelled = False

    @property
    def planned_start(self) -> float:
        return _t(self.origin + self.plan.start)

    @property
    def running(self) -> bool:
        return self.start_at is not None and self.end_at is None

    @property
    def pending(self) -> bool:
        return self.start_at is None and not self.cancelled

    def happened(self, event: int) -> float | None:
        """When the event happened; None if not yet or never (a failed action's end)."""
        if event == START:
            return self.start_at
        return None if self.draw.fails else self.end_at


class SmoothFloor:
    """The floor across the plans of one run: the actions of every plan received, the event
    queue, the busy agents, the state."""

    def __init__(self, state: State) -> None:
        self.state = state
        self.actions: list[_Action] = []
        self.dependents: list[list[int]] = []
        self.queue: list[tuple[float, int, int, int]] = []  # (time, 0 end | 1 start, seq, k)
        self.seq = itertools.count()
        self.busy: set[str] = set()
        self.waiting: list[int] = []
        self.watched: dict[int, GroundAction] = {}
        self.violations: list[str] = []
        self.now = 0.0

    # -- receiving a plan ---------------------------------------------------------------

    def add_plan(self, plan: Sequence[PlanAction], ground: Sequence[GroundAction],
                 order: Sequence[Sequence[Dependency]], draws: Sequence[Draw], origin: float,
                 plan_index: int, shared: frozenset[str]) -> None:
        """Put a plan on the floor from `origin`, after the survivors it interacts with
        (`shared`: the names that order the actions using them, as for `plan_order`)."""
        survivors = self.survivors()
        base = len(self.actions)
        for k, a in enumerate(plan):
            action = _Action(a, ground[k], draws[k], plan_index, origin)
            own = [(base + d.before, d.event, d.gap) for d in order[k]]
            cross = [(i, END, 0.0 if own else a.start) for i in survivors
                     if _interact(self.actions[i].ground, ground[k], shared)]
            action.earliest = origin if own or cross else _t(origin + a.start)
            self.actions.append(action)
            self.dependents.append([])
            for i, event, gap in own + cross:
                self._need(base + k, i, event, gap)
            if action.missing == 0:
                self._push(_t(action.earliest), 1, base + k)

    def _need(self, j: int, i: int, event: int, gap: float) -> None:
        action, before = self.actions[j], self.actions[i]
        action.needs.append((i, event, gap))
        at = before.happened(event)
        if at is not None:
            action.earliest = max(action.earliest, at + gap)
            return
        action.missing += 1
        if not self.dependents[i] or self.dependents[i][-1] != j:  # j's needs come together
            self.dependents[i].append(j)

    # -- the event loop -----------------------------------------------------------------

    def run(self, until: float | None = None, stop_at_failure: bool = True) -> list[int]:
        """Process events (those before `until` only, if given); stop after an action
        failed if `stop_at_failure`. Returns the actions that failed meanwhile."""
        failed: list[int] = []
        while self.queue and (until is None or self.queue[0][0] < until):
            now, kind, _, k = heapq.heappop(self.queue)
            self.now = max(self.now, now)
            if kind == 1:
                self._start(k, now)
            elif self._end(k, now):
                failed.append(k)
                if stop_at_failure:
                    break
        if until is not None:
            self.now = max(self.now, until)
        return failed

    def _push(self, time: float, kind: int, k: int) -> None:
        heapq.heappush(self.queue, (time, kind, next(self.seq), k))

    def _happened(self, k: int, event: int, time: float) -> None:
        for j in self.dependents[k]:
            action = self.actions[j]
            for i, needs, gap in action.needs:
                if i == k and needs == event:
                    action.earliest = max(action.earliest, time + gap)
                    action.missing -= 1
                    if action.missing == 0 and not action.cancelled:
                        self._push(_t(action.earliest), 1, j)

    def _try_start(self, k: int, now: float) -> bool:
        action = self.actions[k]
        g = action.ground
        if action.cancelled:
            return True  # nothing to wait for
        form = begin(self.state, self.busy, g, action.draw)
        if form is None:
            return False
        action.form = form
        action.start_at = now
        if form.over_all:
            self.watched[k] = form
        self._push(_t(now + _t((action.plan.duration or 0.0) * action.draw.factor)), 0, k)
        self._happened(k, START, now)
        return True

    def _start(self, k: int, now: float) -> None:
        if not self._try_start(k, now):
            self.waiting.append(k)
        elif self.waiting:
            self.waiting = [j for j in self.waiting if not self._try_start(j, now)]
        self._watch(now)

    def _end(self, k: int, now: float) -> bool:
        """Action `k` ends; True if it failed."""
        action = self.actions[k]
        form = action.form
        self.watched.pop(k, None)
        finish(self.state, self.busy, form, action.ground, now, self.violations)
        action.end_at = now
        if not action.draw.fails:
            self._happened(k, END, now)
        self.waiting = [j for j in self.waiting if not self._try_start(j, now)]
        self._watch(now)
        return action.draw.fails

    def _watch(self, now: float) -> None:
        check_over_all(self.state, self.watched, lambda k: self.actions[k].ground, now,
                       self.violations)

    # -- what a failure leaves --------------------------------------------------------

    def cancel_dependents(self) -> list[int]:
        """Cancel every action not started that waits (transitively) for a failed action's
        end or for a cancelled action; the cancelled ones, in order."""
        out = []
        for j, action in enumerate(self.actions):  # what j needs comes before j
            if not action.pending:
                continue
            for i, event, _ in action.needs:
                before = self.actions[i]
                if before.cancelled or (event == END and before.draw.fails
                                        and before.end_at is not None):
                    action.cancelled = True
                    out.append(j)
                    break
        self.waiting = [j for j in self.waiting if not self.actions[j].cancelled]
        return out

    def survivors(self) -> list[int]:
        """The actions that go on: running, or not started and not cancelled."""
        return [k for k, a in enumerate(self.actions) if a.running or a.pending]

    def projection(self) -> State:
        """The state once every survivor has done what it was planned to do: their effects
        still to come applied, plan by plan, in each plan's order of events. A running
        action drawn to fail is projected as the floor sees it, succeeding: its own start
        effects in place of its failed form's (which touch only its agents' facts, and
        the pose a navigate tries, so nothing started since relied on the difference)."""
        state = self.state.copy()
        events = []
        for k in self.survivors():
            a = self.actions[k]
            if a.pending or a.draw.fails:
                events.append((a.plan_index, a.planned_start, 1, k, a.ground.start_effects))
            end = _t(a.planned_start + (a.plan.duration or 0.0))
            events.append((a.plan_index, end, 0, k, a.ground.end_effects))
        for *_, effects in sorted(events, key=lambda e: e[:4]):
            state.apply(effects)
        return state

    def blocked(self) -> list[int]:
        """Survivors that can never start: the queue is empty and they still wait."""
        return [] if self.queue else [k for k, a in enumerate(self.actions) if a.pending]

    def executed(self, since: int = 0) -> tuple[ExecutedAction, ...]:
        """The actions that ran, by start time (ties in the order received)."""
        rows = []
        for k, a in enumerate(self.actions[since:], since):
            if a.end_at is None:
                continue
            rows.append((a.start_at, k, ExecutedAction(
                a.form.name, a.form.args, a.form.agents, a.plan_index, a.planned_start,
                a.plan.duration or 0.0, a.start_at, _t(a.end_at - a.start_at),
                failed=a.draw.fails, overrun=a.draw.overrun)))
        return tuple(r[2] for r in sorted(rows, key=lambda r: r[:2]))

    @property
    def last_end(self) -> float:
        return max((a.end_at for a in self.actions if a.end_at is not None), default=self.now)


def _interact(survivor: GroundAction, new: GroundAction, shared: frozenset[str]) -> bool:
    """Whether a re-planned action must wait for a survivor: a name in common (agents,
    things, poses, hands; steps are facts), or a fact the survivor changes that the new
    action reads or changes, or one the survivor still reads that the new one changes."""
    names = (set(survivor.agents) | set(survivor.args)) & shared
    if names.intersection(new.agents) or names.intersection(new.args):
        return True
    changed = {lit.fact for lit in (*survivor.start_effects, *survivor.end_effects)}
    touched = {lit.fact for lit in (*new.conditions, *new.start_effects, *new.end_effects)}
    if changed & touched:
        return True
    read = {lit.fact for lit in survivor.conditions}
    return bool(read & {lit.fact for lit in (*new.start_effects, *new.end_effects)})


__all__ = ["SmoothFloor"]
