"""Warnings: models that parse and reference well but that no planner can solve (an item
connected twice, a thing with nowhere to be, a step nobody can do)."""

from __future__ import annotations

from collections import defaultdict
from typing import NamedTuple

import networkx as nx

from gisdsl.check.context import Context
from gisdsl.check.report import listed, ref_position
from gisdsl.model import NOTHING, ProcessStep, Thing


class LifecycleChecks(Context):
    """Each item's life along the graph, and who can do each step."""

    def lifecycle(self, graph: nx.DiGraph) -> None:
        self.things_somewhere()
        before = self.events_before(graph)
        nothing = Before(None, None, False, False, frozenset())
        for st in self.s.steps:
            family = self.family(st)
            if family is None:
                continue
            item = self.s.thing.get(st.item)
            if item is None or item.kind != "item":
                continue
            self.step_life(st, family, item, before.get(st.key, nothing))
            self.able_agents(st, family, item)

    def things_somewhere(self) -> None:
        """A thing is stored, placed or fetched; a fetched item is not also placed."""
        s = self.s
        steps_by_item: dict[str, list[ProcessStep]] = defaultdict(list)
        for st in s.steps:
            steps_by_item[st.item].append(st)
        for t in s.things:
            fetched = t.kind == "item" and t.name in self.fetched
            if not fetched and not t.stored and t.at is None:
                self.r.warning("thing-nowhere", f"{t.kind} `{t.name}` has nowhere to be: no "
                               "`stored`, no `at`" + (", and no step fetches it"
                                                       if t.kind == "item" else ""), t.pos,
                               hint=f"add `stored BENCH` (or `at BENCH.{t.pose_kind}K`)"
                                    + (", or a fetch step" if t.kind == "item" else ""))
            if fetched and (t.stored or t.at is not None):
                fetch = next(st for st in steps_by_item[t.name] if self.family(st) == "fetch")
                self.r.warning("fetch-but-placed", f"item `{t.name}` is fetched by `{fetch}` but "
                               "also has `stored`/`at`: it would be in the scene before it is "
                               "fetched", fetch.pos,
                               hint="remove `stored`/`at` from the item, or the fetch step",
                               related=[(f"item `{t.name}`", t.pos)])

    def events_before(self, graph: nx.DiGraph) -> dict[tuple[str, str], Before]:
        """For each step, what the connect, fetch and discard steps of its own item before
        it did (`Before`).

        Bit sets over each item's own events, carried along the graph in topological order
        per item (one global bit set per step was quadratic: 50,000 connects made 50,000-bit
        ints). An item's entry is dropped once the order is past the item's last step, since
        no later step can use it, and a step's sets are freed once its children have them;
        each step keeps only what its set says (`ItemEvents.before`), not the set, which for
        one item of 60,000 connects was 60,000 sets of up to 60,000 bits.
        """
        s = self.s
        events: dict[str, list[ProcessStep]] = defaultdict(list)
        bit: dict[tuple[str, str], int] = {}
        for st in s.steps:
            if self.family(st) in ("connect", "fetch", "discard") and st.key not in bit:
                bit[st.key] = 1 << len(events[st.item])
                events[st.item].append(st)
        index = ItemEvents(events, self.family, bit)
        order = list(nx.topological_sort(graph))
        last = {key[0]: i for i, key in enumerate(order)}
        waiting = {key: graph.out_degree(key) for key in order}
        carried: dict[tuple[str, str], dict[str, int]] = {}
        before: dict[tuple[str, str], Before] = {}
        for i, key in enumerate(order):
            sets: dict[str, int] = {}
            for parent in graph.predecessors(key):
                for item, mask in carried[parent].items():
                    sets[item] = sets.get(item, 0) | mask
                if parent in bit:
                    sets[parent[0]] = sets.get(parent[0], 0) | bit[parent]
                waiting[parent] -= 1
                if not waiting[parent]:
                    del carried[parent]
            before[key] = index.before(key, sets.get(key[0], 0))
            if waiting[key]:
                carried[key] = {item: mask for item, mask in sets.items() if last[item] > i}
        return before

    def step_life(self, st: ProcessStep, family: str, item: Thing, before: Before) -> None:
        """What the earlier steps of its item did to the item of this step."""
        s = self.s
        connect, discard, fetched = before.connect, before.discard, before.fetched
        subject = str(st)

        if family == "connect" and connect:
            self.r.warning("reconnect", f"a second connect of the same item in {{subject}}: "
                           f"its step `{connect.name}` already connected it, and a "
                           "connected item cannot be grasped any more", st.pos, subject=subject,
                           hint="remove one of the connect steps, or make it a manipulate step",
                           related=[(f"`{connect}`", connect.pos)])
        if family == "discard" and connect:
            self.r.warning("connected-item", f"a discard of a connected item in {{subject}}: its "
                           f"step `{connect.name}` connected it, so it cannot be grasped "
                           "any more",
                           st.pos, subject=subject, hint="discard it before connecting it",
                           related=[(f"`{connect}`", connect.pos)])
        if discard and not before.fetched_again:
            self.r.warning("after-discard", f"work on a discarded item in {{subject}}: its step "
                           f"`{discard.name}` discarded it before", st.pos, subject=subject,
                           hint="fetch the item again first, or drop the discard step",
                           related=[(f"`{discard}`", discard.pos)])
        if item.name in self.fetched and family != "fetch" and not fetched \
                and not item.stored and item.at is None:
            self.r.warning("before-fetch", "the item may not be there yet for {subject}: no "
                           "fetch step of the item comes before it", st.pos, subject=subject,
                           hint="add the fetch step to its `after` list")
        if item.fixed and family in ("connect", "discard") and not fetched:
            self.r.warning("fixed-thing", "the item is `fixed`, so nobody can grasp it for "
                           "{subject}", st.pos, subject=subject,
                           hint="remove `fixed` from the item, or this step",
                           related=[(f"item `{st.item}`", item.pos)])
        if family in ("manipulate", "collaborate"):
            for t in st.with_:
                tool = s.thing.get(t)
                if tool is not None and tool.kind == "tool" and tool.fixed:
                    self.r.warning("fixed-thing", f"tool `{t}` is `fixed`: nobody can pick it "
                                   f"up for {{subject}}", ref_position(st, "with", t),
                                   subject=subject, hint="remove `fixed` from the tool")
            if st.at:
                self.item_there(st, item, connect, before.connected_at)
        for ref in st.at:
            bench = s.bench.get(ref.bench)
            if bench is not None and bench.agentposes == 0:
                self.r.warning("unreachable", f"{{subject}} happens at `{ref.bench}`, which has "
                               "no agent poses: nobody can stand there", ref.pos,
                               subject=subject, hint=f"give `{ref.bench}` `agentposes 1`")

    def item_there(self, st: ProcessStep, item: Thing, connect: ProcessStep | None,
                   targets: set[str]) -> None:
        """A manipulation works on an item at a thing pose of the bench it happens at
        (`targets`: where the earlier connects put it; `connect`: the first of them)."""
        s = self.s
        bench_name = st.at[0].bench
        bench = s.bench.get(bench_name)
        if bench is None:
            return
        subject = str(st)
        if targets:
            if bench_name not in targets:
                where = ", ".join(f"`{b}`" for b in sorted(targets))
                self.r.warning("item-not-there", f"the item is not at `{bench_name}` for {{subject}}: "
                               f"its step `{connect.name}` connected it at {where}",
                               st.at[0].pos, subject=subject,
                               hint=f"do the step at {where}",
                               related=[(f"`{connect}`", connect.pos)])
            return
        if item.fixed:
            places = {item.at.bench} if item.at is not None else set(item.stored)
        else:
            places = set(item.stored) | ({item.at.bench} if item.at is not None else set())
            places |= self.workbenches
        places = {p for p in places if p in s.bench and s.bench[p].itemposes > 0}
        if bench_name not in places:
            self.r.warning("item-not-there", f"the item can never lie at `{bench_name}` for "
                           "{subject}", st.at[0].pos,
                           subject=subject,
                           hint="do it at a workbench with item poses, at a bench the item is "
                                "stored on, or after connecting it there")

    def able_agents(self, st: ProcessStep, family: str, item: Thing) -> None:
        """Someone must be able to do the step: an agent with a hand that may hold what the
        step needs held.

        Without `by`, the able agents are the agents with hands, cut down by the `for` lists
        of what is held: set operations over those lists, not a test of every agent per step
        (which made this check quadratic on a large site).
        """
        s = self.s
        subject = str(st)
        needed = 2 if family == "collaborate" else 1
        if st.by:
            pool = [s.agent[a] for a in st.by if a in s.agent]
            if len(pool) != len(st.by):
                return  # an unknown agent is already an error
            # who may hold what is an error of its own (agent-may-not-handle); here: hands
            if family == "collaborate" and len(set(st.by)) < 2:
                return
            if len({a.name for a in pool if a.hands > 0}) >= needed:
                return
            handless = [a.name for a in pool if a.hands == 0]
        else:
            if not s.agents:
                return
            pool = s.agents
            if family == "manipulate":
                tools = [self.allowed(t) for t in (st.with_ or (NOTHING,))]
                any_tool = None if any(t is None for t in tools) else set().union(*tools)
                limits = [self.allowed(item.name), any_tool]
            elif family == "collaborate":
                limits = []
            else:
                limits = [self.allowed(item.name)]
            able = self.handy_names
            for limit in limits:
                if limit is not None:
                    able = able & limit
            if len(able) >= needed:
                return
            handless = self.handless
        held = family in ("connect", "fetch", "discard")
        if handless and len(handless) == len(pool):
            what = ("hold " + listed(t for t in st.with_ if t != NOTHING)
                    if family in ("manipulate", "collaborate") and any(t != NOTHING for t in st.with_)
                    else f"hold `{item.name}`" if held else "use a hand")
            why = f"{listed(handless)} {'has' if len(handless) == 1 else 'have'} no hands to {what}"
        elif family == "collaborate":
            why = "a collaboration needs two agents with hands"
        else:
            why = "no agent with hands may handle what it must hold"
        self.r.warning("no-able-agent", f"no agent can do {{subject}}: {why}",
                       ref_position(st, "by", st.by[0]) if st.by else st.pos, subject=subject,
                       hint="give the agent `hands 1`, or let another agent do the step")


class Before(NamedTuple):
    """What a step's own item went through before it: its first connect and first discard
    (in file order), whether a fetch came, whether a fetch came after a discard, and the
    benches its connects put it on."""

    connect: ProcessStep | None
    discard: ProcessStep | None
    fetched: bool
    fetched_again: bool
    connected_at: frozenset[str]


class ItemEvents:
    """The connect, fetch and discard steps of each item as bit sets over its own events (bit
    k: `events[item][k]`), so that what came before a step is asked of its set in a few int
    operations, not listed: an item of 5,000 connect steps listed 12.5 million earlier
    events (and one of 60,000 would have taken half an hour)."""

    def __init__(self, events: dict[str, list[ProcessStep]], family, bit: dict):
        self.events, self.bit = events, bit
        self.masks: dict[tuple[str, str], int] = {}  # (item, family) -> its events of it
        self.at_bench: dict[str, dict[str, int]] = {}  # item -> bench -> its connects there
        self.again: dict[str, int] = {}  # item -> its fetches with a discard before them
        for item, steps in events.items():
            for st in steps:
                f, b = family(st), bit[st.key]
                self.masks[(item, f)] = self.masks.get((item, f), 0) | b
                if f == "connect" and st.at:
                    benches = self.at_bench.setdefault(item, {})
                    benches[st.at[0].bench] = benches.get(st.at[0].bench, 0) | b

    def before(self, key: tuple[str, str], mask: int) -> Before:
        """What the events in `mask` did to the item of step `key`. Steps come in topological
        order, so a fetch is seen before every step whose set holds it: a fetch with a
        discard in its own set is remembered as a fetch after a discard (the discards before
        a fetch before a step are before the step too)."""
        item, own = key[0], self.bit.get(key, 0)
        if own & self.masks.get((item, "fetch"), 0) and mask & self.masks.get((item, "discard"), 0):
            self.again[item] = self.again.get(item, 0) | own
        return Before(self._first(item, "connect", mask), self._first(item, "discard", mask),
                      bool(mask & self.masks.get((item, "fetch"), 0)),
                      bool(mask & self.again.get(item, 0)),
                      frozenset(b for b, m in self.at_bench.get(item, {}).items() if m & mask))

    def _first(self, item: str, family: str, mask: int) -> ProcessStep | None:
        found = mask & self.masks.get((item, family), 0)
        return self.events[item][(found & -found).bit_length() - 1] if found else None
