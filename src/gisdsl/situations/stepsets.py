"""Step sets: the pairs (D, F) of a situation.

D is what is done, F what is done at the end; both are closed under "all parents" (ideals of
the DAG), D ⊆ F and |F \\ D| = n_ps. D = ∅ is a pair's start like any other ideal: the main
problem is (∅, all steps), and the published simple process has 6, 4, 3 and 1 pairs for
n_ps = 1, 2, 3, 4 only when ∅ counts.

Four ways to get them:

- `exact_pairs`: every pair, output-sensitive (each branch of the search yields a pair);
- `paper_pairs`: the published algorithms as written (Algorithm 1: one breadth-first pass
  that grows sub-graphs from Definition 5's start vertex by combinations of children;
  Algorithm 2: quadratic pairing), the baseline;
- `count_pairs` / `pair_counts`: how many pairs, without listing them;
- `sample_pairs`: k pairs drawn uniformly, from the counts.

All work on the vertices of the graph given; `free_graph` (in `graph`) cuts a problem file's
graph down to what is still to do.
"""

from __future__ import annotations

import functools
import itertools
import random
from collections import deque
from functools import cached_property
from typing import Iterable, Iterator, Sequence

import attrs
import networkx as nx

from gisdsl.situations.graph import StepKey, missing_parents, topological_order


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
        self.parents = [self.mask(graph.predecessors(v)) for v in self.keys]
        self.children = [self.mask(graph.successors(v)) for v in self.keys]
        self.all = (1 << self.n) - 1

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


# ---- exact enumeration -----------------------------------------------------------------

def _ideal_masks(p: Poset, base: int = 0, min_size: int = 0, max_size: int | None = None) -> Iterator[int]:
    """The sets X with `base` ∪ X parent-closed, X ∩ base = ∅ and min_size ≤ |X| ≤ max_size.

    Branches on each vertex in topological order, "out" before "in"; a vertex left out blocks
    its descendants. Every branch that is kept ends in an answer: the vertices not blocked
    form, with `base` and those taken, a parent-closed set again, so every size up to their
    number can still be reached. Hence the delay between two answers is O(n), however many
    sets are not ideals. (`base` must itself be parent-closed.)
    """
    desc, everything = p.descendants, p.all
    max_size = p.n if max_size is None else max_size
    stack = [(0, 0, 0, base)]  # (next vertex, taken, |taken|, blocked or in base)
    pop, push = stack.pop, stack.append
    while stack:
        i, taken, size, blocked = pop()
        # the vertices still free to take: from i on, not blocked (those below i are decided)
        free = everything & ~blocked & ~((1 << i) - 1)
        if size == max_size or not free:  # a leaf: nothing more can or may be taken
            if size >= min_size:
                yield taken
            continue
        if size + free.bit_count() == min_size:  # a leaf too: everything left must be taken
            yield taken | free
            continue
        low = free & -free
        i = low.bit_length() - 1
        push((i + 1, taken | low, size + 1, blocked))  # in: every parent is in `base` or taken
        out = blocked | low | desc[i]
        if size + (free & ~out).bit_count() >= min_size:  # pushed last, popped first: out before in
            push((i + 1, taken, size, out))


def ideals(graph: nx.DiGraph | Poset) -> Iterator[frozenset]:
    """Every parent-closed set of steps, the empty one first."""
    p = _poset(graph)
    for m in _ideal_masks(p):
        yield p.keys_of(m)


def _exact_pair_masks(p: Poset, nps: int) -> Iterator[tuple[int, int]]:
    for done in _ideal_masks(p, max_size=p.n - nps):
        # F \ D: an ideal of what is left, grown from D's frontier, of exactly n_ps steps
        for todo in _ideal_masks(p, base=done, min_size=nps, max_size=nps):
            yield done, done | todo


def exact_pairs(graph: nx.DiGraph | Poset, nps: int) -> Iterator[StepPair]:
    """Every pair (D, F) with D ⊆ F both parent-closed and |F \\ D| = nps, each once.

    For each D (in the order of `ideals`), F \\ D is grown from D's frontier. Never builds a set
    that is not part of an answer, never pairs sets quadratically.
    """
    _check_nps(nps)
    p = _poset(graph)
    names: dict[int, frozenset] = {}  # the steps of a mask; F repeats across many D

    def keys(mask: int) -> frozenset:
        found = names.get(mask)
        if found is None:
            if len(names) > 100_000:
                names.clear()
            found = names[mask] = p.keys_of(mask)
        return found

    for done, final in _exact_pair_masks(p, nps):
        yield StepPair(keys(done), keys(final))


# ---- the published algorithms ----------------------------------------------------------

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


def pairs(graph: nx.DiGraph, nps: int, method: str = "exact") -> Iterator[StepPair]:
    if method == "exact":
        return exact_pairs(graph, nps)
    if method == "paper":
        return paper_pairs(graph, nps)
    raise ValueError(f"unknown method {method!r}; use 'exact' or 'paper'")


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


# ---- counting --------------------------------------------------------------------------
#
# A pair is a map f: steps -> {0, 1, 2} (0 in D, 1 in F \ D, 2 outside F) that never decreases
# along an edge. The dynamic programme assigns f along a topological order; its state is what
# the assigned steps impose on the steps still to assign: the bits of `low1` must get at least
# 1, those of `low2` must get 2. Counts are polynomials in x (x^k for |F \ D| = k) packed into
# one Python int, `bits` bits per coefficient (Kronecker substitution): adding two polynomials
# is adding two ints, multiplying by x is a shift.

def _dp_order(p: Poset) -> list[int]:
    """A topological order that keeps few steps "pending" (with an assigned parent but not yet
    assigned themselves), so that the states stay few: take next the ready step that adds the
    fewest pending steps, preferring the child of the step just taken (one chain at a time)."""
    remaining_parents = [m.bit_count() for m in p.parents]
    ready = [i for i in range(p.n) if remaining_parents[i] == 0]
    pending = 0
    order = []
    last = -1
    while ready:
        def cost(i: int) -> tuple:
            after = (pending & ~(1 << i)) | p.children[i]
            return (after.bit_count(), 0 if last >= 0 and (p.children[last] >> i) & 1 else 1, i)
        i = min(ready, key=cost)
        ready.remove(i)
        order.append(i)
        pending = (pending & ~(1 << i)) | p.children[i]
        last = i
        for c in _bits(p.children[i]):
            remaining_parents[c] -= 1
            if remaining_parents[c] == 0:
                ready.append(c)
    return order


class PairTable:
    """The counts of pairs for every n_ps at once, and the uniform ranking of the pairs.

    `polynomial[k]` is the number of pairs with |F \\ D| = k (k = 0 counts the ideals, each
    paired with itself). `unrank(nps, r)` is the r-th pair of a fixed order (the order of
    the dynamic programme: lexicographic on f along `order`), which is what uniform sampling
    needs; it is not the order of `exact_pairs`.
    """

    def __init__(self, graph: nx.DiGraph | Poset):
        self.poset = p = _poset(graph)
        self.order = _dp_order(p)
        self.bits = 2 * p.n + 2  # a count is at most 3^n < 2^(2n+2)
        self.coefficient_mask = (1 << self.bits) - 1
        self._suffix: list[dict[tuple[int, int], int]] | None = None

    @staticmethod
    def _moves(state: tuple[int, int], bit: int, children: int):
        low1, low2 = state
        least = 2 if low2 & bit else 1 if low1 & bit else 0
        low1 &= ~bit
        low2 &= ~bit
        if least == 0:
            yield 0, (low1, low2)
        if least <= 1:
            yield 1, (low1 | children, low2)
        yield 2, (low1, low2 | children)

    @cached_property
    def polynomial(self) -> list[int]:
        p = self.poset
        states: dict[tuple[int, int], int] = {(0, 0): 1}
        for i in self.order:
            bit, children = 1 << i, p.children[i]
            new: dict[tuple[int, int], int] = {}
            for state, poly in states.items():
                for value, nxt in self._moves(state, bit, children):
                    add = poly << self.bits if value == 1 else poly
                    new[nxt] = new.get(nxt, 0) + add
            states = new
        total = sum(states.values())
        return [(total >> (self.bits * k)) & self.coefficient_mask for k in range(p.n + 1)]

    def count(self, nps: int) -> int:
        return self.polynomial[nps] if 0 <= nps <= self.poset.n else 0

    def _suffixes(self) -> list[dict[tuple[int, int], int]]:
        """suffix[j][state]: the completions of `state` over order[j:], as a polynomial."""
        if self._suffix is None:
            p = self.poset
            layers = [{(0, 0)}]
            for i in self.order:
                bit, children = 1 << i, p.children[i]
                layers.append({nxt for s in layers[-1] for _, nxt in self._moves(s, bit, children)})
            suffix: list[dict] = [dict() for _ in layers]
            suffix[-1] = {s: 1 for s in layers[-1]}
            for j in reversed(range(len(self.order))):
                i = self.order[j]
                bit, children = 1 << i, p.children[i]
                after = suffix[j + 1]
                here = {}
                for s in layers[j]:
                    poly = 0
                    for value, nxt in self._moves(s, bit, children):
                        poly += after[nxt] << self.bits if value == 1 else after[nxt]
                    here[s] = poly
                suffix[j] = here
            self._suffix = suffix
        return self._suffix

    def _coefficient(self, poly: int, k: int) -> int:
        return (poly >> (self.bits * k)) & self.coefficient_mask if k >= 0 else 0

    def unrank_masks(self, nps: int, rank: int) -> tuple[int, int]:
        if not 0 <= rank < self.count(nps):
            raise IndexError(f"rank {rank} out of range for {self.count(nps)} pairs")
        p, suffix = self.poset, self._suffixes()
        state, left, done, final = (0, 0), nps, 0, 0
        for j, i in enumerate(self.order):
            bit, children = 1 << i, p.children[i]
            for value, nxt in self._moves(state, bit, children):
                c = self._coefficient(suffix[j + 1][nxt], left - (value == 1))
                if rank < c:
                    break
                rank -= c
            else:  # pragma: no cover - the counts guarantee a branch
                raise AssertionError("inconsistent pair table")
            if value == 0:
                done |= bit
            if value <= 1:
                final |= bit
            left -= value == 1
            state = nxt
        return done, final

    def unrank(self, nps: int, rank: int) -> StepPair:
        done, final = self.unrank_masks(nps, rank)
        return StepPair(self.poset.keys_of(done), self.poset.keys_of(final))


def pair_counts(graph: nx.DiGraph | Poset, nps_list: Iterable[int]) -> dict[int, int]:
    """The number of pairs for each n_ps, without listing any."""
    table = PairTable(graph)
    out = {}
    for nps in nps_list:
        _check_nps(nps)
        out[nps] = table.count(nps)
    return out


def count_pairs(graph: nx.DiGraph | Poset, nps: int) -> int:
    return pair_counts(graph, [nps])[nps]


def sample_pairs(graph: nx.DiGraph | Poset, nps: int, k: int, seed: int | str = 0,
                 replace: bool = False, table: PairTable | None = None) -> list[StepPair]:
    """k pairs drawn uniformly among all pairs with this n_ps.

    Without replacement (the default) the k pairs are distinct: k ranks drawn by
    `random.Random(seed).sample` over range(count), then unranked; when k is at least the
    number of pairs, every pair is returned once. With replacement each draw is independent.
    """
    _check_nps(nps)
    table = table or PairTable(graph)
    total = table.count(nps)
    rng = random.Random(f"gisdsl-pairs:{seed}:{nps}")
    if total == 0:
        return []
    if replace:
        ranks = [rng.randrange(total) for _ in range(k)]
    else:
        ranks = sorted(rng.sample(range(total), k)) if k < total else range(total)
    return [table.unrank(nps, r) for r in ranks]
