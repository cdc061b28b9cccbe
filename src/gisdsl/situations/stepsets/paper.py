"""The published Algorithms 1 and 2, as written (the baseline), and where they differ from
the exact method."""

from __future__ import annotations

import functools
import itertools
from collections import deque
from typing import Iterable, Iterator, Sequence

import attrs
import networkx as nx

from gisdsl.situations.graph import StepKey, missing_parents, topological_order
from gisdsl.situations.stepsets.exact import exact_pairs
from gisdsl.situations.stepsets.poset import StepPair, _bits, _check_nps


VIRTUAL_ROOT = ("", "")  # Definition 5's start vertex when the graph has several start steps


class TooManySubgraphs(ValueError):
    """Algorithm 1 grew more sub-graphs than the caller allowed."""

    def __init__(self, limit: int):
        super().__init__(f"the published Algorithm 1 grows more than {limit:,} sub-graphs here")
        self.limit = limit


def published_start(graph: nx.DiGraph, start: StepKey | None = None) -> StepKey:
    """Definition 5's start vertex: `start` when given, else the graph's one start step (a step
    without parents), else `VIRTUAL_ROOT`, a vertex that is no step, parent of every start step.

    Definition 5 asks for one start vertex of the graph and every sub-graph holds it, so on a
    graph with one start step that step is in every D. With several start steps the paper has
    no start vertex; the virtual one, dropped from every sub-graph, makes the first sub-graph ∅.
    (`start=VIRTUAL_ROOT` grows from it on any graph: D = ∅ is then a D there too.)
    """
    if start is not None:
        if start != VIRTUAL_ROOT and start not in graph:
            raise ValueError(f"the start vertex {start!r} is not a step of the graph")
        return start
    roots = [v for v in graph if graph.in_degree(v) == 0]
    return roots[0] if len(roots) == 1 else VIRTUAL_ROOT


def _children(graph: nx.DiGraph, v) -> list:
    """A vertex's children in the graph's order; the virtual root's are the start steps."""
    return [r for r in graph if graph.in_degree(r) == 0] if v == VIRTUAL_ROOT else list(graph.successors(v))


def bfs_vertices(graph: nx.DiGraph, start: StepKey) -> list:
    """Algorithm 1, line 2: the vertices in breadth-first order from `start`, each vertex's
    children in the graph's order (the file's). Steps that `start` does not reach are left out:
    no sub-graph can hold them."""
    order, seen, queue = [start], {start}, deque([start])
    while queue:
        v = queue.popleft()
        for c in _children(graph, v):
            if c not in seen:
                seen.add(c)
                order.append(c)
                queue.append(c)
    return order


@functools.lru_cache(maxsize=64)
def _combination_table(masks: tuple[int, ...]) -> tuple[int, ...]:
    return tuple(sum(c) for r in range(1, len(masks) + 1) for c in itertools.combinations(masks, r))


def _combinations(masks: list[int]) -> Iterable[int]:
    """Every non-empty combination of the masks, as one mask each, by size. Listed once for a
    few children; for many (2^k of them) made one at a time, so that the sub-graph limit stops
    the growth before the combinations fill the memory."""
    if len(masks) <= 16:
        return _combination_table(tuple(masks))
    return (sum(c) for r in range(1, len(masks) + 1) for c in itertools.combinations(masks, r))


def paper_subgraphs(graph: nx.DiGraph, start: StepKey | None = None, limit: int | None = None) -> list[frozenset]:
    """Algorithm 1 as published: one pass over the vertices in breadth-first order; each vertex
    extends every sub-graph found so far that holds it, by every combination of its children.

    The first sub-graph is {start} (`published_start`; the virtual root is dropped from every
    sub-graph, so then it is ∅). The algorithm never looks at parents: with joins it adds a
    child when one parent is in, whatever the others, so it yields sets no execution reaches.
    Every parent-closed set holding the start is among its sub-graphs all the same (a step's
    breadth-first parent comes before it and is in every parent-closed set that holds it).

    Sub-graphs are listed in the order found, each once (line 12 is a set union). Within one
    vertex the loop runs over the sub-graphs found before that vertex: those it adds itself
    hold the vertex too, but extending them again gives only unions already added. 167,984
    sub-graphs on the 25-step grippers (examples/grippers_extended.gis); `limit` stops the
    growth with `TooManySubgraphs`.
    """
    root = published_start(graph, start)
    order = bfs_vertices(graph, root)
    index = {v: i for i, v in enumerate(order)}
    first = 1 << index[root]
    found, seen = [first], {first}
    for v in order:
        bit = 1 << index[v]
        masks = [1 << index[c] for c in _children(graph, v)]  # lines 4-5: the children's combinations
        if not masks:
            continue
        for j in range(len(found)):  # the sub-graphs found before this vertex (see above)
            sub = found[j]
            if sub & bit:
                for combination in _combinations(masks):
                    grown = sub | combination
                    if grown not in seen:
                        seen.add(grown)
                        found.append(grown)
                        if limit is not None and len(found) > limit:
                            raise TooManySubgraphs(limit)
    steps = [v if v != VIRTUAL_ROOT else None for v in order]
    return [frozenset(steps[i] for i in _bits(sub) if steps[i] is not None) for sub in found]


def paper_pairs(graph: nx.DiGraph, nps: int, subgraphs: Sequence[frozenset] | None = None) -> Iterator[StepPair]:
    """Algorithm 2 as published: every two sub-graphs where the second contains the first and
    has exactly nps more steps (a quadratic scan of all pairs of sub-graphs)."""
    _check_nps(nps)
    subs = paper_subgraphs(graph) if subgraphs is None else subgraphs
    for first in subs:
        for second in subs:
            if len(second) == len(first) + nps and first <= second:
                yield StepPair(first, second)

@attrs.frozen
class Comparison:
    """Where the published method and the exact one differ, for one n_ps.

    `unreachable`: pairs the published method yields whose D or F holds a step without all its
    parents (no execution reaches them), with the steps lacking parents; `missed`: exact pairs
    the published method does not yield.
    """

    nps: int
    paper: int
    exact: int
    common: int
    unreachable: tuple[tuple[StepPair, dict], ...]
    missed: tuple[StepPair, ...]


def unclosed_subgraphs(graph: nx.DiGraph, subgraphs: Sequence[frozenset]) -> list[tuple[frozenset, dict]]:
    """The published sub-graphs that hold a step without all its parents, with what they lack
    (cheap where pairing them all is not: every pair with one of them as D or F is unreachable)."""
    order = topological_order(graph)
    parents = {v: tuple(graph.predecessors(v)) for v in order}
    out = []
    for sub in subgraphs:
        lacking = {}
        for v in order:
            if v in sub:
                missing = tuple(p for p in parents[v] if p not in sub)
                if missing:
                    lacking[v] = missing
        if lacking:
            out.append((sub, lacking))
    return out


def compare_methods(graph: nx.DiGraph, nps: int, subgraphs: Sequence[frozenset] | None = None) -> Comparison:
    subs = paper_subgraphs(graph) if subgraphs is None else subgraphs
    paper = list(dict.fromkeys(paper_pairs(graph, nps, subs)))
    exact = list(exact_pairs(graph, nps))
    exact_set, paper_set = set(exact), set(paper)
    unreachable = []
    for pair in paper:
        if pair not in exact_set:
            lacking = {**missing_parents(graph, pair.done), **missing_parents(graph, pair.final)}
            unreachable.append((pair, lacking))
    return Comparison(nps, len(paper), len(exact), len(paper_set & exact_set), tuple(unreachable),
                      tuple(p for p in exact if p not in paper_set))


