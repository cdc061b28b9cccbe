"""Situations of long sites (issue 21: a chain of 10,000 items grew to 12 GB, a site at the
100,000-step limit to 9.8 GB): counting and sampling hold what the answer needs, not poses x
things x steps. Tested through structure (the width of the ints, what is built, what is drawn,
equality with the rules as first written), never through a clock."""

from __future__ import annotations

import heapq
import json
import math
import random
import sys

import networkx as nx
import pytest
from click.testing import CliRunner
from hypothesis import given, settings, strategies as st

from gisdsl.check import load_text
from gisdsl.cli import cli
from gisdsl.situations.count import count_situations, count_text
from gisdsl.situations.graph import process_graph, topological_order
from gisdsl.situations.placements import Groups, count_placements, placeable, random_placement
from gisdsl.situations.problems import SituationSet
from gisdsl.situations.scenes import allowed_placements, draw_scenes
from gisdsl.situations.stepsets import PairTable, Poset, distinct_ranks, exact_pairs

from situation_sites import chain_graph

HEAD = ("scenario long\nrobot robot1\nhuman human1\nroom hall {\n"
        "  itemsbench pallet1 { agentposes 1 itemposes %d }\n"
        "  toolbench tools { agentposes 1 toolposes 1 }\n"
        "  workbench work { agentposes 2 itemposes 1 toolposes 1 } }\n"
        "item part[1..%d] stored pallet1\ntool driver stored tools\n")


def chain_site(items: int) -> str:
    """`items` items, each with one step after the previous item's (bench/long_sites.py)."""
    steps = "\n".join(f"  part{i} {{ s1 manipulate with driver at work"
                      + (f" after part{i - 1}.s1" if i > 1 else "") + " }"
                      for i in range(1, items + 1))
    return HEAD % (items, items) + f"process {{\n{steps}\n}}\n"


def chains(count: int, length: int) -> nx.DiGraph:
    return chain_graph([((f"c{c}", f"s{k}"), (f"c{c}", f"s{k + 1}"))
                        for c in range(count) for k in range(length - 1)])


@st.composite
def shuffled_dags(draw, max_vertices: int = 12):
    """Random DAGs whose vertices are listed in a random order (not a topological one)."""
    n = draw(st.integers(1, max_vertices))
    names = draw(st.permutations(range(n)))
    graph = nx.DiGraph()
    graph.add_nodes_from((f"v{names[i]}", "s") for i in range(n))
    for child in range(1, n):
        for parent in draw(st.sets(st.integers(0, child - 1), max_size=3)):
            graph.add_edge((f"v{names[parent]}", "s"), (f"v{names[child]}", "s"))
    return graph


# ---- the step-set pairs --------------------------------------------------------------------

def test_a_chain_of_2000_steps_counts_with_ints_as_wide_as_its_counts():
    """A chain has n - k + 1 pairs of n_ps k; the coefficients were packed 2n + 2 bits wide
    for every degree up to n (4,000 bits x 2,001 coefficients per state for this chain)."""
    table = PairTable(chains(1, 2_000), max_nps=12)
    assert table.polynomial == [2_001 - k for k in range(13)]
    assert table.bits < 200
    assert table.kept.bit_length() == 13 * table.bits


def test_independent_chains_count_as_a_product_of_their_own_polynomials():
    """2,000 chains of five steps: 2,000 pieces, each counted on its own, then multiplied."""
    table = PairTable(chains(2_000, 5), max_nps=6)
    assert len(table._pieces()) == 2_000
    one = [6 - k for k in range(6)] + [0]  # a chain of five: 6 - k pairs of n_ps k
    expected = [1] + [0] * 6
    for _ in range(2_000):
        expected = [sum(expected[i] * one[k - i] for i in range(k + 1)) for k in range(7)]
    assert table.polynomial == expected


def test_counting_never_builds_the_bit_sets_of_each_vertex():
    """A vertex's bit set is as wide as its place in the order: all of them together are
    quadratic in the steps (1.2 GB for 100,000); counting works without them."""
    poset = Poset(chains(1, 5_000))
    PairTable(poset, max_nps=4).polynomial
    assert "parents" not in poset.__dict__ and "children" not in poset.__dict__


def _reference_dp_order(p: Poset) -> list[int]:
    """The order's rule as first written: each time, the ready step with the fewest pending
    steps after it, then the child of the step just taken, then the first."""
    remaining = [m.bit_count() for m in p.parents]
    ready = [i for i in range(p.n) if remaining[i] == 0]
    pending, order, last = 0, [], -1
    while ready:
        def cost(i):
            after = (pending & ~(1 << i)) | p.children[i]
            return (after.bit_count(), 0 if last >= 0 and (p.children[last] >> i) & 1 else 1, i)
        i = min(ready, key=cost)
        ready.remove(i)
        order.append(i)
        pending = (pending & ~(1 << i)) | p.children[i]
        last = i
        for c in range(p.n):
            if (p.children[i] >> c) & 1:
                remaining[c] -= 1
                if remaining[c] == 0:
                    ready.append(c)
    return order


@settings(max_examples=150, deadline=None)
@given(shuffled_dags())
def test_the_order_of_the_counting_is_the_rule_as_first_written(graph):
    """The order decides which pair a rank is, so a sample: the heap must not change it."""
    table = PairTable(graph)
    assert table.order == _reference_dp_order(table.poset)


@settings(max_examples=150, deadline=None)
@given(shuffled_dags())
def test_the_topological_order_is_networkx_lexicographical_one(graph):
    index = {v: i for i, v in enumerate(graph)}
    assert topological_order(graph) == list(nx.lexicographical_topological_sort(graph, key=index.get))


@settings(max_examples=40, deadline=None)
@given(shuffled_dags(max_vertices=9), st.integers(1, 4))
def test_unranking_through_checkpoints_gives_every_pair_once(graph, nps):
    table = PairTable(graph, nps)
    ranked = table.pairs_at(nps, list(range(table.count(nps))))
    assert len(set(ranked)) == len(ranked)
    assert set(ranked) == set(exact_pairs(graph, nps))


def test_sampling_keeps_one_table_in_a_block_of_steps():
    table = PairTable(chains(1, 400), max_nps=4)
    table.pairs_at(4, [0, 200, 396])
    block, kept = table._checkpoints
    assert block == 20 and len(kept) <= 400 // block + 2


def test_a_sample_from_more_situations_than_a_range_can_hold_is_drawn():
    """70 independent steps have more than 2^63 pairs of n_ps 4: `random.sample(range(n))`
    cannot take such a range; the ranks are drawn one by one, distinct."""
    graph = nx.DiGraph()
    graph.add_nodes_from((f"i{k}", "s") for k in range(70))
    space = SituationSet(graph, [4], scenes=1)
    assert space.size > sys.maxsize
    sample = space.sample(5, seed=3)
    assert len({(s.done, s.final) for s in sample}) == 5 and all(s.n_ps == 4 for s in sample)
    ranks = distinct_ranks(random.Random(1), 10 ** 40, 50)
    assert len(set(ranks)) == 50 and all(0 <= r < 10 ** 40 for r in ranks)
    assert distinct_ranks(random.Random(1), 1_000, 5) == random.Random(1).sample(range(1_000), 5)


# ---- scenes ----------------------------------------------------------------------------------

def test_things_stored_alike_share_one_tuple_of_poses():
    """2,000 items on a pallet of 2,000 poses: one tuple, not 2,000 (10^8 names at 10,000)."""
    site = load_text(chain_site(2_000), "chain.gis")
    agents, things = allowed_placements(site)
    assert len({id(p) for n, p in things.items() if n.startswith("part")}) == 1
    groups = Groups(things)
    assert len(groups.poses) == 2 and len(groups.atoms[0]) == 2


def test_counting_placements_works_on_groups_and_atoms():
    """Two groups that share a pallet are counted by how many poses of each atom they take;
    5,000 keys on 5,000 poses are one group: 5,000! without a state per key."""
    a, b = ("p1", "p2", "p3"), ("p2", "p3", "p4")
    allowed = {"x": a, "y": a, "z": b}
    brute = sum(1 for x in a for y in a for z in b if len({x, y, z}) == 3)
    assert count_placements(allowed) == brute == 10
    poses = tuple(f"p{k}" for k in range(5_000))
    assert count_placements({f"k{k}": poses for k in range(5_000)}) == math.factorial(5_000)
    assert placeable({f"k{k}": poses for k in range(5_000)})
    assert not placeable({f"k{k}": poses for k in range(5_001)})
    assert not placeable({"x": ("p1",), "y": ("p1", "p2")}, taken={"p2"})


def _reference_random_placement(allowed, rng, taken=()):
    """The draw as first written: each key's free poses listed, one chosen."""
    keys = list(allowed)
    for _ in range(8):
        order = keys[:]
        rng.shuffle(order)
        order.sort(key=lambda k: len(allowed[k]) > 1)
        used, placed = set(taken), {}
        for k in order:
            free = [p for p in allowed[k] if p not in used]
            if not free:
                break
            placed[k] = rng.choice(free)
            used.add(placed[k])
        else:
            return {k: placed[k] for k in keys}
    return "fell back"


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_the_indexed_draw_draws_what_listing_the_free_poses_drew(data):
    """Scene k of every site stays what it was: the same stream, the same placement."""
    poses = [f"p{i}" for i in range(data.draw(st.integers(1, 9)))]
    shared = tuple(data.draw(st.permutations(poses)))
    allowed = {}
    for k in range(data.draw(st.integers(0, 7))):
        own = data.draw(st.booleans())
        allowed[f"k{k}"] = shared if not own else tuple(
            data.draw(st.lists(st.sampled_from(poses), max_size=6)))
    taken = set(data.draw(st.lists(st.sampled_from(poses), max_size=2)))
    seed = data.draw(st.integers(0, 10 ** 6))
    expected = _reference_random_placement(allowed, random.Random(seed), taken)
    if expected != "fell back":
        assert random_placement(allowed, random.Random(seed), taken) == expected


def test_counting_the_situations_of_a_long_chain_draws_no_scene():
    """The count needs how many scenes there are, which the number of distinct scenes says:
    250 draws of 2,000 items are left undrawn until a problem is written."""
    site = load_text(chain_site(2_000), "chain.gis")
    counted = count_situations("chain.gis", process_graph(site.scenario), site, nps=[4, 12],
                               scenes=250, seed=1)
    assert counted.scene_count == 250 and counted.counts == {4: 1_997, 12: 1_989}
    assert not counted.scene_set.drawn
    assert counted.scene_set.distinct > 10 ** 1000


def test_a_site_with_fewer_scenes_than_asked_says_so_without_drawing():
    text = HEAD % (2, 2) + "process { part[1..2] { s1 manipulate with driver at work } }\n"
    scenes = draw_scenes(load_text(text, "two.gis"), 30, seed=1)
    # 2 orders of the items on their 2 poses x 12 of the 2 agents on 4 agent poses
    assert len(scenes) == scenes.distinct == 2 * 12
    assert scenes.short and not scenes.drawn
    assert len(scenes.draws) == 24 and scenes.drawn


# ---- counts too long to print -----------------------------------------------------------------

def test_a_count_of_more_than_24_digits_is_shown_rounded_and_given_exact_in_json(tmp_path):
    """100 independent steps have C(100, 4) x 2^96 pairs of n_ps 4 (36 digits): the table
    rounds it, --json gives every digit."""
    steps = "\n".join(f"  part{i} {{ s1 manipulate with driver at work }}" for i in range(1, 101))
    path = tmp_path / "wide.gis"
    path.write_text(HEAD % (100, 100) + f"process {{\n{steps}\n}}\n")
    exact = math.comb(100, 4) * 2 ** 96
    assert count_text(11 ** 10_000) == "≈ 8.449e+10,413" and count_text(12_345) == "12,345"
    assert count_text(10 ** 24 - 1) == "999,999,999,999,999,999,999,999"
    assert count_text(exact) == "≈ 3.106e+35"
    result = CliRunner().invoke(cli, ["situations", str(path), "--nps", "4", "--count-only",
                                      "--scenes", "1"])
    assert result.exit_code == 0 and "≈ 3.106e+35" in result.output
    data = json.loads(CliRunner().invoke(cli, ["situations", str(path), "--json", "--nps", "4",
                                               "--count-only"]).output)
    assert data["pairs"]["4"] == exact


def test_the_json_of_a_count_past_python_s_digit_limit_is_exact(tmp_path, monkeypatch):
    """Python refuses to print an int of more than 4,300 digits unless asked; a count of the
    situations of 10,000 chains has 10,414."""
    from gisdsl.cli.output import print_json

    printed = []
    monkeypatch.setattr("click.echo", lambda text, **_: printed.append(text))
    print_json({"total": 7 ** 6_000})
    assert printed[0].endswith("}") and len(printed[0]) > 5_000
    assert sys.get_int_max_str_digits() == 4_300  # and the limit is back
