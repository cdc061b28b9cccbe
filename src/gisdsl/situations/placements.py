"""Placements: every key (an agent, a thing) on one of its allowed poses, no two on one pose.
How many there are, whether there is one, every one listed, and one drawn at random.

Keys given the same sequence of poses (the things stored on the same benches share one)
form a *group*, and the poses allowed to the same groups an *atom*: poses of one atom are
interchangeable. Counting and deciding work on groups and atoms, never on keys x poses:
10,000 items on a pallet of 10,000 poses are one group and one atom, not 10^8 pairs (which
once took 12 GB). The random draw is the published one, key by key on a pose drawn among its
free ones, with each group's free poses indexed (a Fenwick tree), so that it costs
O(keys log poses) and draws exactly what listing the free poses of every key did.
"""

from __future__ import annotations

import math
import random
from functools import cached_property
from typing import Iterable, Iterator, Mapping, Sequence

import networkx as nx

Allowed = Mapping[str, Sequence[str]]


class Groups:
    """The keys of an allowed mapping, grouped by the sequence of poses they were given."""

    def __init__(self, allowed: Allowed):
        self.allowed = allowed
        self.keys = list(allowed)
        self.poses: list[Sequence[str]] = []  # each group's poses, as given
        self.members: list[list[str]] = []
        self.of: dict[str, int] = {}
        index: dict[int, int] = {}  # by identity: comparing 10,000-pose tuples is no cheaper
        for key, poses in allowed.items():
            g = index.get(id(poses))
            if g is None:
                g = index[id(poses)] = len(self.poses)
                self.poses.append(poses)
                self.members.append([])
            self.members[g].append(key)
            self.of[key] = g

    @cached_property
    def atoms(self) -> tuple[list[tuple[int, ...]], list[int]]:
        """(the groups that allow each atom, the number of poses of each atom)."""
        allowing: dict[str, list[int]] = {}
        for g, poses in enumerate(self.poses):
            for p in dict.fromkeys(poses):
                allowing.setdefault(p, []).append(g)
        sizes: dict[tuple[int, ...], int] = {}
        for groups in allowing.values():
            sizes[tuple(groups)] = sizes.get(tuple(groups), 0) + 1
        return list(sizes), list(sizes.values())

    def components(self) -> list[tuple[list[int], list[int]]]:
        """(groups, atoms) that compete for poses, directly or through others."""
        atom_groups, _ = self.atoms
        parent = list(range(len(self.poses)))

        def find(g: int) -> int:
            while parent[g] != g:
                parent[g] = parent[parent[g]]
                g = parent[g]
            return g

        for groups in atom_groups:
            for g in groups[1:]:
                parent[find(g)] = find(groups[0])
        found: dict[int, tuple[list[int], list[int]]] = {}
        for g in range(len(self.poses)):
            found.setdefault(find(g), ([], []))[0].append(g)
        for a, groups in enumerate(atom_groups):
            found[find(groups[0])][1].append(a)
        return list(found.values())

    @cached_property
    def occurrences(self) -> dict[str, list[tuple[int, int]]]:
        """pose -> (group, index) of every place it has in a group's sequence."""
        where: dict[str, list[tuple[int, int]]] = {}
        for g, poses in enumerate(self.poses):
            for i, p in enumerate(poses):
                where.setdefault(p, []).append((g, i))
        return where

    @cached_property
    def alone(self) -> list[bool]:
        """Whether each group has its poses to itself, each once (the usual case: then a
        plain list of its free poses does, as nothing else takes from it)."""
        where = self.occurrences
        return [all(len(where[p]) == 1 for p in poses) for poses in self.poses]


# ---- how many, and whether one exists ---------------------------------------------------

def count_placements(allowed: Allowed, limit: int = 200_000) -> int | None:
    """How many ways to put every key on one allowed pose, no two on one pose; None when a
    component is too tangled to count within `limit` states (then the number is large)."""
    groups = Groups(allowed)
    _, sizes = groups.atoms
    total = 1
    for members, atoms in groups.components():
        if len(members) == 1:  # the usual case: things stored on the same benches
            total *= math.perm(sum(sizes[a] for a in atoms), len(groups.members[members[0]]))
            continue
        count = _count_component(groups, members, atoms, limit)
        if count is None:
            return None
        total *= count
    return total


def _count_component(groups: Groups, members: list[int], atoms: list[int],
                     limit: int) -> int | None:
    """The placements of several groups that share poses: a dynamic programme over how many
    poses of each atom are taken, one group at a time (all its keys at once)."""
    atom_groups, sizes = groups.atoms
    column = {a: j for j, a in enumerate(atoms)}
    capacity = [sizes[a] for a in atoms]
    states: dict[tuple[int, ...], int] = {(0,) * len(atoms): 1}
    for g in sorted(members, key=lambda g: sum(g in atom_groups[a] for a in atoms)):
        own = [column[a] for a in atoms if g in atom_groups[a]]
        m = len(groups.members[g])
        new: dict[tuple[int, ...], int] = {}
        for used, ways in states.items():
            for taken, more in _spread(m, own, used, capacity):
                new[taken] = new.get(taken, 0) + ways * more
                if len(new) > limit:
                    return None
        states = new
    return sum(states.values())


def _spread(m: int, own: list[int], used: tuple[int, ...], sizes: list[int]
            ) -> Iterator[tuple[tuple[int, ...], int]]:
    """Every way to put m distinct keys on the free poses of the atoms `own`: (the taken
    counts after, the number of placements that give them)."""
    if not own:
        if m == 0:
            yield used, 1
        return
    j, rest = own[0], own[1:]
    free = sizes[j] - used[j]
    low = 0 if rest else m
    for c in range(low, min(m, free) + 1):
        ways = math.comb(m, c) * math.perm(free, c)
        after = used[:j] + (used[j] + c,) + used[j + 1:]
        for taken, more in _spread(m - c, rest, after, sizes):
            yield taken, ways * more


def placeable(allowed: Allowed, taken: Iterable[str] = ()) -> bool:
    """Whether every key fits on a distinct allowed pose not `taken`: a flow from the groups
    to the atoms they allow (Hall's condition), not a matching of keys x poses."""
    groups, taken = Groups(allowed), set(taken)
    if taken:
        left = [tuple(p for p in poses if p not in taken) for poses in groups.poses]
        groups = Groups({k: left[groups.of[k]] for k in groups.keys})
    atom_groups, sizes = groups.atoms
    graph = nx.DiGraph()
    for g, members in enumerate(groups.members):
        graph.add_edge("source", ("group", g), capacity=len(members))
    for a, (allowing, size) in enumerate(zip(atom_groups, sizes)):
        graph.add_edge(("atom", a), "sink", capacity=size)
        for g in allowing:
            graph.add_edge(("group", g), ("atom", a))
    need = len(groups.keys)
    if need == 0 or "sink" not in graph:
        return need == 0
    return nx.maximum_flow_value(graph, "source", "sink") == need


# ---- listing and drawing ----------------------------------------------------------------

def all_placements(allowed: Allowed) -> Iterator[dict[str, str]]:
    """Every placement, in a fixed order (backtracking over the keys in order)."""
    keys = list(allowed)

    def place(j: int, used: frozenset, chosen: dict) -> Iterator[dict[str, str]]:
        if j == len(keys):
            yield dict(chosen)
            return
        for pose in allowed[keys[j]]:
            if pose not in used:
                chosen[keys[j]] = pose
                yield from place(j + 1, used | {pose}, chosen)
                del chosen[keys[j]]

    yield from place(0, frozenset(), {})


class _FreePoses:
    """The poses of each group still free, in the group's order: how many, and the r-th of
    them taken. A group with its poses to itself keeps them in a list (taking the r-th is a
    `pop`); the others share a Fenwick tree each over the places of their sequence, so that
    a pose taken by one group leaves the others too, in O(log n)."""

    def __init__(self, groups: Groups, taken: set[str]):
        self.groups = groups
        self.lists: list[list[str] | None] = []
        self.trees: list[list[int] | None] = []
        self.count: list[int] = []
        for g, poses in enumerate(groups.poses):
            if groups.alone[g]:
                free = [p for p in poses if p not in taken] if taken else list(poses)
                self.lists.append(free)
                self.trees.append(None)
                self.count.append(len(free))
            else:
                self.lists.append(None)
                self.trees.append(_all_ones(len(poses)))
                self.count.append(len(poses))
        for p in taken:
            self._use_shared(p)

    def take(self, g: int, r: int) -> str:
        """The r-th free pose (from 0) of group g, in the group's order, now taken."""
        free = self.lists[g]
        if free is not None:
            self.count[g] -= 1
            return free.pop(r)
        tree = self.trees[g]
        n, at = len(tree) - 1, 0
        step = 1 << n.bit_length()
        while step:
            nxt = at + step
            if nxt <= n and tree[nxt] <= r:
                at, r = nxt, r - tree[nxt]
            step >>= 1
        pose = self.groups.poses[g][at]
        self._use_shared(pose)
        return pose

    def _use_shared(self, pose: str) -> None:
        for g, i in self.groups.occurrences.get(pose, ()):
            tree, j = self.trees[g], i + 1
            if tree is None:
                continue  # a group alone: `taken` was left out of its list
            while j < len(tree):
                tree[j] -= 1
                j += j & -j
            self.count[g] -= 1


def _all_ones(n: int) -> list[int]:
    """The Fenwick tree of n ones: place j holds the lowest set bit of j."""
    return [0] + [j & -j for j in range(1, n + 1)]


def random_placement(allowed: Allowed, rng: random.Random, taken: Iterable[str] = (),
                     groups: Groups | None = None) -> dict[str, str] | None:
    """Each key, in a random order, on a pose drawn uniformly among its allowed poses still
    free; keys with a single allowed pose go first. When the draw paints itself into a corner
    it is redrawn, and after a few failures each choice is checked by a matching (slower, but
    never stuck); None only when no placement exists at all. The same stream gives the same
    placement as listing each key's free poses and choosing among them. `groups` is
    `Groups(allowed)`, made once by a caller that draws many placements of one mapping."""
    from gisdsl.emit.scene import match  # the emitter is floor 2, like this module

    taken = set(taken)
    keys = list(allowed)
    groups = groups or Groups(allowed)
    single = {k for k in keys if len(allowed[k]) <= 1}
    of, choice = groups.of, rng.choice
    for _ in range(8):
        order = keys[:]
        rng.shuffle(order)
        order.sort(key=lambda k: k not in single)
        free, placed = _FreePoses(groups, taken), {}
        count = free.count
        for k in order:
            g = of[k]
            if not count[g]:
                break
            # choice(range(n)) draws the index that choice(list of the n free poses) would
            placed[k] = free.take(g, choice(range(count[g])))
        else:
            return {k: placed[k] for k in keys}
    if not placeable(allowed, taken):
        return None
    used, placed = set(taken), {}
    order = keys[:]
    rng.shuffle(order)
    for j, k in enumerate(order):
        rest = {r: allowed[r] for r in order[j + 1:]}
        free_poses = [p for p in allowed[k] if p not in used]
        rng.shuffle(free_poses)
        for p in free_poses:
            if match(rest, used | {p}) is not None:
                placed[k] = p
                used.add(p)
                break
    return {k: placed[k] for k in keys}
