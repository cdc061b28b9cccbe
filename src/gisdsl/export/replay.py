"""The exported behaviour tree executed: the py_trees tree of each plan ticked on the
simulator's floor, in `simulate_run`'s loop in the dispatcher's place.

The floor is the simulator's own (`simulate.dispatch.Floor`): its event queue, its state,
its noise and failure draws, its rules for starting an action (its agents free, its
at-start conditions holding, nothing started after a failure) and for ending one. One thing
is taken from it: it no longer decides when an action is ready. The tree does: an `Act`
begins its action when the waits before it have succeeded, and the floor then starts it as
the dispatcher starts a ready action. The tree is ticked after every event the floor
handles (and at each wait's deadline), so an action is ready at the instant its last wait
is over, as the dispatcher makes it; with the same seed the trace is the same, byte for
byte (tests/export/test_replay.py), and a change to the floor's rules reaches both.
"""

from __future__ import annotations

import heapq
from typing import Sequence

from gisdsl.check.site import Site
from py_trees.common import Status

from gisdsl.export.pytrees import BEGUN, DONE, FAILED, IDLE, RUNNING, build_tree
from gisdsl.order.partial import partial_order
from gisdsl.order.plan_order import EVENT_NAMES, Dependency
from gisdsl.planners.plans import PlanAction
from gisdsl.simulate.dispatch import Outcome, Floor
from gisdsl.simulate.failures import Draw
from gisdsl.simulate.state import GroundAction, State

_TICK = 2  # a wake-up: after the starts of its instant


class TreeFloor(Floor):
    """The simulator's floor, with readiness left to the tree (`pytrees.Floor`)."""

    __slots__ = ("now", "events", "begun", "wakes")

    def __init__(self, state: State, plan: Sequence[PlanAction],
                 ground: Sequence[GroundAction], order: Sequence[Sequence[Dependency]],
                 draws: Sequence[Draw], origin: float, plan_index: int) -> None:
        super().__init__(state, plan, ground, order, draws, origin, plan_index)
        self.queue.clear()  # the tree begins the actions, not the order
        self.now = origin
        self.events: dict[tuple[int, str], float] = {}
        self.begun: set[int] = set()
        self.wakes: set[float] = set()  # the wake-ups queued: one tick per instant asked for

    def happened(self, k: int, event: int, time: float) -> None:
        self.events[(k, EVENT_NAMES[event])] = time

    # the pytrees.Floor the leaves drive
    def event_time(self, action: int, event: str) -> float | None:
        return self.events.get((action, event))

    def wake_at(self, time: float) -> None:
        if time not in self.wakes:
            self.wakes.add(time)
            self.push(time, _TICK, -1)

    def begin(self, action: int) -> None:
        self.begun.add(action)
        self.push(self.now, 1, action)

    def status(self, action: int) -> str:
        if self.end_at[action] is not None:
            return FAILED if self.draws[action].fails else DONE
        if self.start_at[action] is not None:
            return RUNNING
        return BEGUN if action in self.begun else IDLE


class _Leaves:
    """The floor as the tree's leaves see it (`happened` is the floor's own hook)."""

    def __init__(self, floor: TreeFloor):
        self.floor = floor

    @property
    def now(self) -> float:
        return self.floor.now

    @property
    def origin(self) -> float:
        return self.floor.origin

    def happened(self, action: int, event: str) -> float | None:
        return self.floor.event_time(action, event)

    def wake_at(self, time: float) -> None:
        self.floor.wake_at(time)

    def begin(self, action: int) -> None:
        self.floor.begin(action)

    def status(self, action: int) -> str:
        return self.floor.status(action)


class TreeDispatcher:
    """`dispatch` for `simulate_run(dispatcher=...)`: each plan's tree, ticked on the floor."""

    def __init__(self, site: Site, planner: str | None = None):
        self.site, self.planner = site, planner
        self.trees: list = []  # the root of each plan's tree, for a caller to look at

    def __call__(self, state: State, plan: Sequence[PlanAction],
                 ground: Sequence[GroundAction], order: Sequence[Sequence[Dependency]],
                 draws: Sequence[Draw], origin: float, plan_index: int = 0) -> Outcome:
        floor = TreeFloor(state, plan, ground, order, draws, origin, plan_index)
        root = build_tree(partial_order(self.site, plan, ground, self.planner, order),
                          _Leaves(floor))
        self.trees.append(root)
        root.tick_once()
        queue, pop = floor.queue, heapq.heappop
        while queue:
            now, kind, _, k = pop(queue)
            floor.now = now
            if kind == 1:
                floor.start(k, now)
            elif kind == 0:
                floor.end(k, now)
            else:
                floor.wakes.discard(now)
            if root.status not in (Status.SUCCESS, Status.FAILURE):
                root.tick_once()
        return floor.outcome()


__all__ = ["TreeDispatcher", "TreeFloor"]
