"""How many pairs (D, F) there are for each n_ps, without listing them, and k of them drawn
uniformly from those counts."""

from __future__ import annotations

import heapq
import math
import random
import sys
from functools import cached_property
from typing import Iterable, Iterator, Sequence

import networkx as nx

from gisdsl.situations.stepsets.poset import Poset, StepPair, _check_nps, _poset


# A pair is a map f: steps -> {0, 1, 2} (0 in D, 1 in F \ D, 2 outside F) that never decreases
# along an edge. The dynamic programme assigns f along an order of the steps (`_dp_order`);
# its state is what the assigned steps impose on the steps still to assign: the bits of
# `low1` must get at least 1, those of `low2` must get 2. Bit b of a state is the step b
# places after the one about to be assigned, so a state is as wide as the edges are long in
# that order, not as the process (a chain of 100,000 steps has states of two bits, not of
# 100,000). Counts are polynomials in x (x^k for |F \ D| = k), cut after the largest n_ps
# asked for, packed into one Python int, `bits` bits per coefficient (Kronecker
# substitution): adding two polynomials is adding two ints, multiplying by x is a shift.

def _dp_order(poset: Poset) -> list[int]:
    """A topological order that keeps few steps "pending" (with an assigned parent but not yet
    assigned themselves), so that the states stay few: take next the ready step that adds the
    fewest pending steps, preferring the child of the step just taken (one chain at a time),
    then the first in the poset's order.

    A ready step with parents is pending already, and leaves; a step adds those of its
    children not pending yet (`fresh`). Each child becoming pending lowers `fresh` of its
    other parents once, and a heap keeps the ready steps by it: O((steps + edges) log steps).
    """
    parents, children = poset.parent_lists, poset.child_lists
    n = len(parents)
    left = [len(ps) for ps in parents]
    fresh = [len(cs) for cs in children]
    pending = [False] * n
    ready = [False] * n
    heap: list[tuple[int, int]] = []

    def key(i: int) -> int:
        return fresh[i] - (1 if parents[i] else 0)

    def make_ready(i: int) -> None:
        ready[i] = True
        heapq.heappush(heap, (key(i), i))

    for i in range(n):
        if not left[i]:
            make_ready(i)
    order: list[int] = []
    last_ready: list[int] = []  # the children of the step just taken that it made ready
    while len(order) < n:
        while not ready[heap[0][1]] or heap[0][0] != key(heap[0][1]):
            heapq.heappop(heap)  # an entry a later change of `fresh` replaced
        best = (heap[0][0], 1, heap[0][1])
        for c in last_ready:
            if ready[c]:
                best = min(best, (key(c), 0, c))
        i = best[2]
        ready[i] = False
        order.append(i)
        last_ready = []
        for c in children[i]:
            if not pending[c]:
                pending[c] = True
                for p in parents[c]:
                    fresh[p] -= 1
                    if ready[p]:
                        heapq.heappush(heap, (key(p), p))
            left[c] -= 1
            if not left[c]:
                make_ready(c)
                last_ready.append(c)
    return order


def _chains(poset: Poset) -> tuple[list[int], list[int]]:
    """A partition of the steps into chains, grown greedily along the topological order:
    (the chain of each step, the length of each chain). The number of ideals is at most the
    product of (length + 1): an ideal meets each chain in a prefix."""
    chain_of = [0] * poset.n
    lengths: list[int] = []
    open_tails: set[int] = set()
    for i in range(poset.n):
        grown = next((p for p in poset.parent_lists[i] if p in open_tails), None)
        if grown is None:
            chain_of[i] = len(lengths)
            lengths.append(1)
        else:
            open_tails.discard(grown)
            chain_of[i] = chain_of[grown]
            lengths[chain_of[i]] += 1
        open_tails.add(i)
    return chain_of, lengths


def _unpacked(poly: int, bits: int, degree: int) -> list[int]:
    mask = (1 << bits) - 1
    return [(poly >> (bits * k)) & mask for k in range(degree + 1)]


def _product(polys: list[list[int]], degree: int) -> list[int]:
    """The product of polynomials (coefficient lists), cut after `degree`: multiplied pairwise
    (a balanced tree), each multiplication one product of ints packed as wide as its largest
    coefficient needs (Kronecker substitution)."""
    polys = polys or [[1] + [0] * degree]
    while len(polys) > 1:
        paired = [_times(a, b, degree) for a, b in zip(polys[::2], polys[1::2])]
        polys = paired + polys[len(paired) * 2:]
    return polys[0]


def _times(a: list[int], b: list[int], degree: int) -> list[int]:
    bits = max(a).bit_length() + max(b).bit_length() + (degree + 1).bit_length() + 1
    packed = [sum(c << (bits * k) for k, c in enumerate(p)) for p in (a, b)]
    return _unpacked(packed[0] * packed[1], bits, degree)


class PairTable:
    """The counts of pairs for every n_ps up to `max_nps` at once, and the uniform ranking of
    the pairs.

    `polynomial[k]` is the number of pairs with |F \\ D| = k (k = 0 counts the ideals, each
    paired with itself). `unrank(nps, r)` is the r-th pair of a fixed order (the order of
    the dynamic programme: lexicographic on f along `order`), which is what uniform sampling
    needs; it is not the order of `exact_pairs`. Coefficients above `max_nps` (all of them
    by default) are dropped, and each coefficient is given the bits its bound needs
    (`_ideal_bound` times the ways to choose F \\ D), so that a chain of 10,000 steps counts
    with ints of hundreds of bits, not of 10^8.
    """

    def __init__(self, graph: nx.DiGraph | Poset, max_nps: int | None = None):
        self.poset = p = _poset(graph)
        self.order = _dp_order(p)
        self.degree = p.n if max_nps is None else max(0, min(max_nps, p.n))
        position = {v: j for j, v in enumerate(self.order)}
        # each step's children as offsets from its own place in `order`
        self.children = [sum(1 << (position[c] - j) for c in p.child_lists[v])
                         for j, v in enumerate(self.order)]
        self.chain_of, self.chain_lengths = _chains(p)
        bound = math.prod(n + 1 for n in self.chain_lengths) * math.comb(
            p.n, min(self.degree, p.n // 2))
        self.bits = min(2 * p.n + 2, bound.bit_length() + 1)  # a count is at most 3^n too
        self.coefficient_mask = (1 << self.bits) - 1
        self.kept = (1 << (self.bits * (self.degree + 1))) - 1  # degrees 0 to `degree`

    @staticmethod
    def _moves(state: tuple[int, int], children: int) -> Iterator[tuple[int, tuple[int, int]]]:
        """(value, the next state) for the step at bit 0 of `state`."""
        low1, low2 = state
        least = 2 if low2 & 1 else 1 if low1 & 1 else 0
        if least == 0:
            yield 0, (low1 >> 1, low2 >> 1)
        if least <= 1:
            yield 1, ((low1 | children) >> 1, low2 >> 1)
        yield 2, (low1 >> 1, (low2 | children) >> 1)

    def _times_x(self, poly: int) -> int:
        return (poly << self.bits) & self.kept

    @cached_property
    def polynomial(self) -> list[int]:
        """The counts, piece by piece: where no edge leads from the steps walked so far to
        those still ahead, each side counts on its own and the pair polynomial of the whole
        is the product of the pieces'. 10,000 chains are 10,000 small polynomials, not one
        as large as the answer carried through 100,000 steps."""
        pieces = [self._piece(lo, hi) for lo, hi in self._pieces()]
        return _product(pieces, self.degree)

    def _pieces(self) -> list[tuple[int, int]]:
        """The runs [lo, hi) of `order` that no edge leaves."""
        out, lo, reach = [], 0, 0
        for j, children in enumerate(self.children):
            reach = max(reach, j + children.bit_length() - 1)
            if reach <= j:
                out.append((lo, j + 1))
                lo = j + 1
        return out

    def _piece(self, lo: int, hi: int) -> list[int]:
        """The polynomial of the steps order[lo:hi], packed as tightly as its bound allows."""
        chains = [self.chain_lengths[c] for c in dict.fromkeys(self.chain_of[v]
                                                                   for v in self.order[lo:hi])]
        bound = math.prod(n + 1 for n in chains) * math.comb(hi - lo, min(self.degree, (hi - lo) // 2))
        bits = bound.bit_length() + 1
        kept = (1 << (bits * (self.degree + 1))) - 1
        states: dict[tuple[int, int], int] = {(0, 0): 1}
        for children in self.children[lo:hi]:
            new: dict[tuple[int, int], int] = {}
            for state, poly in states.items():
                for value, nxt in self._moves(state, children):
                    add = ((poly << bits) & kept) if value == 1 else poly
                    new[nxt] = new.get(nxt, 0) + add
            states = new
        return _unpacked(sum(states.values()), bits, self.degree)

    def count(self, nps: int) -> int:
        if nps > self.degree and nps <= self.poset.n:
            raise ValueError(f"this table counts n_ps up to {self.degree}, not {nps}")
        return self.polynomial[nps] if 0 <= nps <= self.poset.n else 0

    @cached_property
    def _layers(self) -> list[list[tuple[int, int]]]:
        """The states the dynamic programme reaches before each step (and after the last)."""
        layers = [[(0, 0)]]
        for children in self.children:
            layers.append(list(dict.fromkeys(nxt for s in layers[-1]
                                             for _, nxt in self._moves(s, children))))
        return layers

    def _suffix_from(self, j: int, after: dict[tuple[int, int], int]) -> dict[tuple[int, int], int]:
        """suffix[j] from suffix[j + 1]: the completions of each state before step j."""
        children, here = self.children[j], {}
        for s in self._layers[j]:
            poly = 0
            for value, nxt in self._moves(s, children):
                poly += self._times_x(after[nxt]) if value == 1 else after[nxt]
            here[s] = poly
        return here

    @cached_property
    def _checkpoints(self) -> tuple[int, dict[int, dict]]:
        """(block length B, suffix[j] for every j that is a multiple of B, and the last): the
        suffix tables are kept one in B (B about the square root of the steps) and each
        block is worked out again when unranking walks through it, so that sampling from
        100,000 steps holds a few hundred tables, not 100,000."""
        n = len(self.order)
        block = max(1, math.isqrt(n))
        kept = {n: {s: 1 for s in self._layers[n]}}
        suffix = kept[n]
        for j in reversed(range(n)):
            suffix = self._suffix_from(j, suffix)
            if j % block == 0:
                kept[j] = suffix
        return block, kept

    def _coefficient(self, poly: int, k: int) -> int:
        return (poly >> (self.bits * k)) & self.coefficient_mask if k >= 0 else 0

    def unrank_many(self, nps: int, ranks: Sequence[int]) -> list[tuple[int, int]]:
        """The (D, F) masks of several ranks at once (in the poset's bits), walking the steps
        block by block with each block's suffix tables worked out from its checkpoint."""
        total = self.count(nps)
        for rank in ranks:
            if not 0 <= rank < total:
                raise IndexError(f"rank {rank} out of range for {total} pairs")
        n, (block, kept) = len(self.order), self._checkpoints
        walks = [[(0, 0), nps, rank, 0, 0] for rank in ranks]  # state, left, rank, D, F
        for start in range(0, n, block):
            end = min(n, start + block)
            tables = {end: kept[end]}
            for j in reversed(range(start + 1, end)):
                tables[j] = self._suffix_from(j, tables[j + 1])
            for j in range(start, end):
                self._step_walks(walks, j, tables[j + 1])
        return [(done, final) for _, _, _, done, final in walks]

    def _step_walks(self, walks: list[list], j: int, after: dict) -> None:
        bit = 1 << self.order[j]
        for walk in walks:
            state, left, rank = walk[0], walk[1], walk[2]
            for value, nxt in self._moves(state, self.children[j]):
                c = self._coefficient(after[nxt], left - (value == 1))
                if rank < c:
                    break
                rank -= c
            else:  # pragma: no cover - the counts guarantee a branch
                raise AssertionError("inconsistent pair table")
            walk[0], walk[1], walk[2] = nxt, left - (value == 1), rank
            if value == 0:
                walk[3] |= bit
            if value <= 1:
                walk[4] |= bit

    def unrank_masks(self, nps: int, rank: int) -> tuple[int, int]:
        return self.unrank_many(nps, [rank])[0]

    def unrank(self, nps: int, rank: int) -> StepPair:
        return self.pairs_at(nps, [rank])[0]

    def pairs_at(self, nps: int, ranks: Sequence[int]) -> list[StepPair]:
        """The pairs of these ranks, in the order given."""
        keys = self.poset.keys_of
        return [StepPair(keys(done), keys(final)) for done, final in self.unrank_many(nps, ranks)]


def distinct_ranks(rng: random.Random, total: int, k: int) -> list[int]:
    """k distinct ranks of range(total), drawn uniformly: `rng.sample(range(total), k)`, or,
    for a total past what a range can have as its length (2^63; 10,000 chains have a count
    of 10,414 digits), k draws of `rng.randrange(total)` with a repeat drawn again."""
    if total <= sys.maxsize:
        return rng.sample(range(total), k)
    seen: dict[int, None] = {}
    while len(seen) < k:
        seen.setdefault(rng.randrange(total))
    return list(seen)


def pair_counts(graph: nx.DiGraph | Poset, nps_list: Iterable[int]) -> dict[int, int]:
    """The number of pairs for each n_ps, without listing any."""
    nps_list = list(nps_list)
    for nps in nps_list:
        _check_nps(nps)
    table = PairTable(graph, max(nps_list, default=0))
    return {nps: table.count(nps) for nps in nps_list}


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
    table = table or PairTable(graph, nps)
    total = table.count(nps)
    rng = random.Random(f"gisdsl-pairs:{seed}:{nps}")
    if total == 0:
        return []
    if replace:
        ranks = [rng.randrange(total) for _ in range(k)]
    else:
        ranks = sorted(distinct_ranks(rng, total, k)) if k < total else range(total)
    return table.pairs_at(nps, list(ranks))
