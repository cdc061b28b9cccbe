"""The two sets of a pair (D, F) and the bit-set view of a process graph that the searches,
the counting and the sampling of step sets share."""

from __future__ import annotations

from functools import cached_property
from typing import Iterable, Iterator

import attrs
import networkx as nx

from gisdsl.situations.graph import topological_order


def _frozen(steps: Iterable) -> frozenset:
    return steps if type(steps) is frozenset else frozenset(steps)


@attrs.frozen
class StepPair:
    """One (D, F): `done` = D, `final` = F."""

    done: frozenset = attrs.field(converter=_frozen)
    final: frozenset = attrs.field(converter=_frozen)

    @property
    def todo(self) -> frozenset:
        """F \\ D: the steps the situation asks to finish."""
        return self.final - self.done

    @property
    def nps(self) -> int:
        return len(self.final) - len(self.done)

    n_ps = nps


class Poset:
    """A DAG over bit positions: vertex i is bit i, in a topological order of the graph.

    Sets are Python ints, which keeps the searches below fast and their order deterministic.
    """

    def __init__(self, graph: nx.DiGraph):
        self.graph = graph
        self.keys: list = topological_order(graph)
        self.index = {v: i for i, v in enumerate(self.keys)}
        self.n = len(self.keys)
        self.parent_lists = [[self.index[u] for u in graph.predecessors(v)] for v in self.keys]
        self.child_lists = [[self.index[w] for w in graph.successors(v)] for v in self.keys]
        self.all = (1 << self.n) - 1

    # The bit sets of each vertex's parents and children, made when a search needs them: a
    # vertex's set is as wide as its place in the order, so all of them together are
    # quadratic in the steps (1.2 GB for 100,000), which counting does without.
    @cached_property
    def parents(self) -> list[int]:
        return [_mask_of(ps) for ps in self.parent_lists]

    @cached_property
    def children(self) -> list[int]:
        return [_mask_of(cs) for cs in self.child_lists]

    def mask(self, vertices: Iterable) -> int:
        m = 0
        for v in vertices:
            m |= 1 << self.index[v]
        return m

    def keys_of(self, mask: int) -> frozenset:
        return frozenset(self.keys[i] for i in _bits(mask))

    @cached_property
    def descendants(self) -> list[int]:
        """Each vertex's descendants (itself excluded), computed bottom-up."""
        desc = [0] * self.n
        for i in reversed(range(self.n)):
            m = 0
            for c in _bits(self.children[i]):
                m |= (1 << c) | desc[c]
            desc[i] = m
        return desc

    def closed(self, mask: int) -> bool:
        return all(self.parents[i] & ~mask == 0 for i in _bits(mask))


def _mask_of(indices: Iterable[int]) -> int:
    m = 0
    for i in indices:
        m |= 1 << i
    return m


def _bits(mask: int) -> Iterator[int]:
    while mask:
        low = mask & -mask
        yield low.bit_length() - 1
        mask ^= low


def _poset(graph: nx.DiGraph | Poset) -> Poset:
    return graph if isinstance(graph, Poset) else Poset(graph)


def _check_nps(nps: int) -> None:
    if nps < 1:
        raise ValueError(f"n_ps must be at least 1, not {nps}")

