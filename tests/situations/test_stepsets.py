"""Step-set pairs: exact, published, counted and sampled, against brute force."""

from __future__ import annotations

import itertools
from collections import Counter

import networkx as nx
import pytest
from hypothesis import given, settings, strategies as st
from scipy.stats import chisquare

from gisdsl.situations.graph import is_closed, process_graph
from gisdsl.situations.stepsets import (VIRTUAL_ROOT, PairTable, StepPair, TooManySubgraphs, compare_methods,
                                        count_pairs, exact_pairs, ideals, pair_counts, paper_pairs,
                                        paper_subgraphs, published_start, sample_pairs)

from situation_sites import chain_graph, dags, grippers, simple_process


def brute_force_pairs(graph: nx.DiGraph, nps: int) -> set[StepPair]:
    vertices = list(graph)
    by_size = [[frozenset(s) for s in itertools.combinations(vertices, r) if is_closed(graph, s)]
               for r in range(len(vertices) + 1)]
    return {StepPair(d, f) for r in range(len(vertices) + 1 - nps)
            for d in by_size[r] for f in by_size[r + nps] if d <= f}


def test_the_published_simple_process_has_6_4_3_and_1_exact_pairs():
    graph = simple_process()
    assert [len(list(exact_pairs(graph, n))) for n in (1, 2, 3, 4)] == [6, 4, 3, 1]
    assert pair_counts(graph, [1, 2, 3, 4]) == {1: 6, 2: 4, 3: 3, 4: 1}


def _sets(*groups: str) -> set[frozenset]:
    """`"a b"` -> {("a", "s"), ("b", "s")}: the hand-worked sub-graphs below, short."""
    return {frozenset((v, "s") for v in group.split()) for group in groups}


def _graph(edges: str) -> nx.DiGraph:
    """`"a>b a>c"` -> a graph on ("a", "s") ... with the edges in the order written."""
    return chain_graph([((u, "s"), (v, "s")) for u, v in (e.split(">") for e in edges.split())])


def test_the_published_pass_on_the_simple_process_grows_five_sub_graphs_from_its_start_step():
    # Algorithm 1 by hand. DsGs = {{1.1}}; bfs: 1.1, 1.2, 2.1, 3.1.
    # 1.1 (children 1.2): {1.1} -> {1.1, 1.2}
    # 1.2 (children 2.1, 3.1; combinations {2.1}, {3.1}, {2.1, 3.1}): {1.1, 1.2} -> three more
    # 2.1, 3.1: no children. Definition 5's start 1.1 is in every sub-graph, so D never is ∅.
    graph = simple_process()
    one, two, a, b = ("item1", "step1"), ("item1", "step2"), ("item2", "step1"), ("item3", "step1")
    assert published_start(graph) == one
    assert paper_subgraphs(graph) == [frozenset(s) for s in
                                      ({one}, {one, two}, {one, two, a}, {one, two, b}, {one, two, a, b})]
    # Algorithm 2 by hand on those five, n_ps = 1..4: 5, 3, 1 and 0 pairs; the exact method's
    # other pairs are those with D = ∅ (the main problem among them)
    assert [len(list(paper_pairs(graph, n))) for n in (1, 2, 3, 4)] == [5, 3, 1, 0]
    for n in (1, 2, 3, 4):
        assert set(exact_pairs(graph, n)) - set(paper_pairs(graph, n)) == \
            {p for p in exact_pairs(graph, n) if not p.done}
    # grown from a virtual root above the start step instead, ∅ is the first sub-graph
    assert paper_subgraphs(graph, start=VIRTUAL_ROOT)[0] == frozenset()
    assert [len(list(paper_pairs(graph, n, paper_subgraphs(graph, start=VIRTUAL_ROOT))))
            for n in (1, 2, 3, 4)] == [6, 4, 3, 1]


def test_the_published_pass_extends_every_sub_graph_holding_the_vertex_in_breadth_first_order():
    # a -> b -> c -> x -> y and a -> x: the join x is first reached from a, so the bfs order
    # a, x, b, c, y is not topological (x before its parent c).
    # a (children x, b):  {a} -> {a,x} {a,b} {a,x,b}
    # x (children y):     {a,x} {a,x,b} -> {a,x,y} {a,x,b,y}
    # b (children c):     {a,b} {a,x,b} {a,x,b,y} -> {a,b,c} {a,x,b,c} {a,x,b,y,c}
    # c (children x):     {a,b,c} {a,x,b,c} {a,x,b,y,c} -> nothing new
    # y: no children. Nine sub-graphs; four hold x without c, which no execution reaches.
    graph = _graph("a>x a>b b>c c>x x>y")
    found = paper_subgraphs(graph)
    assert len(found) == len(set(found)) == 9
    assert set(found) == _sets("a", "a x", "a b", "a x b", "a x y", "a x b y", "a b c", "a x b c",
                               "a x b c y")
    assert found[:4] == [frozenset(s) for s in _sets("a")] + [
        frozenset([("a", "s"), ("x", "s")]), frozenset([("a", "s"), ("b", "s")]),
        frozenset([("a", "s"), ("x", "s"), ("b", "s")])]
    assert sum(not is_closed(graph, s) for s in found) == 4


def test_the_published_pass_grows_from_a_virtual_start_when_the_graph_has_several_start_steps():
    # p -> r <- q. Definition 5 has no start vertex here: a virtual one, parent of p and q,
    # dropped from every sub-graph. root (children p, q): ∅ -> {p} {q} {p,q};
    # p (children r): {p} {p,q} -> {p,r} {p,q,r}; q (children r): {q} -> {q,r}; r: none.
    graph = _graph("p>r q>r")
    assert published_start(graph) == VIRTUAL_ROOT
    assert set(paper_subgraphs(graph)) == _sets("", "p", "q", "p q", "p r", "p q r", "q r")
    assert len(paper_subgraphs(graph)) == 7


def test_the_published_pass_stops_at_its_limit_before_the_combinations_of_a_wide_fork_fill_the_memory():
    graph = chain_graph([(("hub", "s"), (f"leaf{k}", "s")) for k in range(40)])  # 2^40 - 1 combinations
    with pytest.raises(TooManySubgraphs):
        paper_subgraphs(graph, limit=1000)


def _algorithm_1_as_printed(graph: nx.DiGraph) -> set[frozenset]:
    """The published pseudo-code line by line, on Python sets, as an oracle: the inner loop
    runs over DsGs as it grows (the printed loop does not say it takes a copy)."""
    start = published_start(graph)
    children = (lambda v: [r for r in graph if graph.in_degree(r) == 0] if v == VIRTUAL_ROOT
                else list(graph.successors(v)))
    dsgs = [frozenset([start])]                                            # line 1
    bfs, queue = [start], [start]                                          # line 2
    while queue:
        for c in children(queue.pop(0)):
            if c not in bfs:
                bfs.append(c)
                queue.append(c)
    for bfs_vertex in bfs:                                                 # line 3
        ch = children(bfs_vertex)                                          # line 4
        ch_cos = [set(c) for r in range(1, len(ch) + 1) for c in itertools.combinations(ch, r)]  # 5
        i = 0
        while i < len(dsgs):                                               # line 6
            vertices = dsgs[i]                                             # line 7
            if bfs_vertex in vertices:                                     # line 8
                for ch_co in ch_cos:                                       # line 9
                    new = vertices | ch_co                                 # lines 10-11
                    if new not in dsgs:
                        dsgs.append(new)                                   # line 12
            i += 1
    return {s - {VIRTUAL_ROOT} for s in dsgs}


@settings(max_examples=100, deadline=None)
@given(dags(max_vertices=9))
def test_the_published_pass_is_the_printed_pseudo_code(graph):
    found = paper_subgraphs(graph)
    assert len(found) == len(set(found))
    assert set(found) == _algorithm_1_as_printed(graph)


@settings(max_examples=100, deadline=None)
@given(dags(max_vertices=10))
def test_every_parent_closed_set_holding_the_start_is_a_published_sub_graph(graph):
    start = published_start(graph)
    found = set(paper_subgraphs(graph))
    for ideal in ideals(graph):
        if start == VIRTUAL_ROOT or start in ideal:
            assert ideal in found


def test_the_empty_set_is_a_d_and_the_main_problem_is_a_pair():
    graph = simple_process()
    assert StepPair(frozenset(), frozenset(graph)) in set(exact_pairs(graph, 4))
    assert next(ideals(graph)) == frozenset()


@settings(max_examples=100, deadline=None)
@given(dags(), st.integers(1, 6))
def test_exact_enumeration_equals_a_brute_force_over_all_subsets(graph, nps):
    listed = list(exact_pairs(graph, nps))
    assert len(listed) == len(set(listed))
    assert set(listed) == brute_force_pairs(graph, nps)


@settings(max_examples=150, deadline=None)
@given(dags(), st.integers(1, 6))
def test_every_pair_is_two_closed_sets_one_inside_the_other_nps_apart(graph, nps):
    for pair in exact_pairs(graph, nps):
        assert pair.done <= pair.final
        assert is_closed(graph, pair.done) and is_closed(graph, pair.final)
        assert len(pair.final - pair.done) == nps == pair.nps


@settings(max_examples=80, deadline=None)
@given(dags(max_vertices=10))
def test_counts_equal_the_length_of_the_enumeration(graph):
    table = PairTable(graph)
    for nps in range(1, graph.number_of_nodes() + 2):
        assert table.count(nps) == len(list(exact_pairs(graph, nps)))
    assert table.polynomial[0] == len(list(ideals(graph)))


@settings(max_examples=100, deadline=None)
@given(dags(max_vertices=10, forest=True), st.integers(1, 5))
def test_the_published_method_equals_the_exact_one_on_the_d_holding_its_start_when_no_step_has_two_parents(
        graph, nps):
    paper = list(paper_pairs(graph, nps))
    assert len(paper) == len(set(paper))
    start = published_start(graph)
    assert set(paper) == {p for p in exact_pairs(graph, nps) if start == VIRTUAL_ROOT or start in p.done}


@settings(max_examples=60, deadline=None)
@given(dags(max_vertices=9), st.integers(1, 4))
def test_unranking_is_a_bijection_onto_the_pairs(graph, nps):
    table = PairTable(graph)
    ranked = [table.unrank(nps, r) for r in range(table.count(nps))]
    assert len(set(ranked)) == len(ranked)
    assert set(ranked) == set(exact_pairs(graph, nps))


@settings(max_examples=60, deadline=None)
@given(dags(), st.integers(1, 5), st.integers(0, 30), st.integers(0, 10**6))
def test_sampled_pairs_are_valid_and_distinct(graph, nps, k, seed):
    sampled = sample_pairs(graph, nps, k, seed)
    assert len(sampled) == min(k, count_pairs(graph, nps))
    assert len(set(sampled)) == len(sampled)
    for pair in sampled:
        assert is_closed(graph, pair.done) and is_closed(graph, pair.final)
        assert pair.done <= pair.final and pair.nps == nps


def test_sampling_is_uniform_within_a_chi_square_tolerance():
    graph = chain_graph([("a", "b"), ("a", "c"), ("b", "d"), ("c", "d"), ("d", "e"), ("x", "e")])
    nps = 2
    population = list(exact_pairs(graph, nps))
    draws = 200 * len(population)
    hits = Counter(sample_pairs(graph, nps, draws, seed=7, replace=True))
    assert set(hits) <= set(population)
    observed = [hits[p] for p in population]
    assert chisquare(observed).pvalue > 0.001


def test_the_same_seed_samples_the_same_pairs_and_another_seed_others():
    graph = process_graph(grippers())
    assert sample_pairs(graph, 4, 20, seed=3) == sample_pairs(graph, 4, 20, seed=3)
    assert sample_pairs(graph, 4, 20, seed=3) != sample_pairs(graph, 4, 20, seed=4)


def test_the_published_method_yields_steps_without_their_parents_on_the_grippers():
    graph = process_graph(grippers())
    comparison = compare_methods(graph, 4)
    assert comparison.exact == 276 and comparison.common == 272
    assert comparison.paper > comparison.exact
    # it misses only the pairs with D = ∅: base.step1, its start, is in every sub-graph
    assert len(comparison.missed) == 4 and all(not p.done for p in comparison.missed)
    pair, lacking = comparison.unreachable[0]
    assert lacking and not (is_closed(graph, pair.done) and is_closed(graph, pair.final))
    for step, parents in lacking.items():
        assert all(p in graph.pred[step] for p in parents)


def test_the_grippers_have_442_pairs_for_nps_4_to_12():
    graph = process_graph(grippers())
    assert pair_counts(graph, [4, 6, 8, 10, 12]) == {4: 276, 6: 119, 8: 39, 10: 7, 12: 1}
    assert len(paper_subgraphs(graph)) == 439


def test_counting_ten_independent_chains_matches_the_closed_form():
    # one chain of 6 steps has C(8, 2) = 28 pairs (D <= F, both prefixes); ten chains: 28^10
    graph = chain_graph([((f"c{c}", f"s{k}"), (f"c{c}", f"s{k + 1}")) for c in range(10) for k in range(5)])
    assert sum(PairTable(graph).polynomial) == 28 ** 10


def test_counting_a_sixty_step_graph_of_interleaved_chains_with_joins():
    edges = []
    for c in range(10):
        for k in range(1, 6):
            edges.append(((f"part{c}", f"step{k - 1}"), (f"part{c}", f"step{k}")))
            if c and k % 2 == 0:
                edges.append(((f"part{c - 1}", f"step{k - 1}"), (f"part{c}", f"step{k}")))
    graph = chain_graph(edges)
    assert graph.number_of_nodes() == 60
    counts = pair_counts(graph, [4, 6, 8, 10, 12])
    assert all(c > 0 for c in counts.values())


def test_nps_below_one_is_refused():
    with pytest.raises(ValueError):
        list(exact_pairs(simple_process(), 0))
