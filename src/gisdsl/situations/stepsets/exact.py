"""Every pair (D, F), listed exactly and output-sensitively: the method gisdsl uses."""

from __future__ import annotations

from typing import Iterator

import networkx as nx

from gisdsl.situations.stepsets.poset import Poset, StepPair, _check_nps, _poset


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

