"""How many pairs (D, F) there are for each n_ps, without listing them, and k of them drawn
uniformly from those counts."""

from __future__ import annotations

import random
from functools import cached_property
from typing import Iterable

import networkx as nx

from gisdsl.situations.stepsets.poset import Poset, StepPair, _bits, _check_nps, _poset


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
