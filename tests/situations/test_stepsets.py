"""Step-set pairs: exact, published, counted and sampled, against brute force."""

from __future__ import annotations

import itertools
from collections import Counter

import networkx as nx
import pytest
from hypothesis import given, settings, strategies as st
from scipy.stats import chisquare

from gisdsl.situations.graph import is_closed, process_graph
from gisdsl.situations.stepsets import (PairTable, StepPair, compare_methods, count_pairs, exact_pairs,
                                        ideals, pair_counts, paper_pairs, paper_subgraphs, sample_pairs)

from situation_sites import chain_graph, grippers, simple_process


@st.composite
def dags(draw, max_vertices: int = 12, forest: bool = False):
    """Random DAGs: vertices 0..n-1, edges only from lower to higher numbers."""
    n = draw(st.integers(1, max_vertices))
    graph = nx.DiGraph()
    graph.add_nodes_from((f"i{v}", "s") for v in range(n))
    for child in range(1, n):
        if forest:
            parent = draw(st.integers(-1, child - 1))
            if parent >= 0:
                graph.add_edge((f"i{parent}", "s"), (f"i{child}", "s"))
        else:
            for parent in draw(st.sets(st.integers(0, child - 1), max_size=3)):
                graph.add_edge((f"i{parent}", "s"), (f"i{child}", "s"))
    return graph


def brute_force_pairs(graph: nx.DiGraph, nps: int) -> set[StepPair]:
    vertices = list(graph)
    by_size = [[frozenset(s) for s in itertools.combinations(vertices, r) if is_closed(graph, s)]
               for r in range(len(vertices) + 1)]
    return {StepPair(d, f) for r in range(len(vertices) + 1 - nps)
            for d in by_size[r] for f in by_size[r + nps] if d <= f}


def test_the_published_simple_process_has_6_4_3_and_1_pairs():
    graph = simple_process()
    assert [len(list(exact_pairs(graph, n))) for n in (1, 2, 3, 4)] == [6, 4, 3, 1]
    assert pair_counts(graph, [1, 2, 3, 4]) == {1: 6, 2: 4, 3: 3, 4: 1}
    assert [len(list(paper_pairs(graph, n))) for n in (1, 2, 3, 4)] == [6, 4, 3, 1]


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
def test_the_published_method_equals_the_exact_one_when_no_step_has_two_parents(graph, nps):
    paper = list(paper_pairs(graph, nps))
    assert len(paper) == len(set(paper))
    assert set(paper) == set(exact_pairs(graph, nps))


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
    assert comparison.exact == comparison.common == 276
    assert comparison.paper > comparison.exact
    assert not comparison.missed
    pair, lacking = comparison.unreachable[0]
    assert lacking and not (is_closed(graph, pair.done) and is_closed(graph, pair.final))
    for step, parents in lacking.items():
        assert all(p in graph.pred[step] for p in parents)


def test_the_grippers_have_442_pairs_for_nps_4_to_12():
    graph = process_graph(grippers())
    assert pair_counts(graph, [4, 6, 8, 10, 12]) == {4: 276, 6: 119, 8: 39, 10: 7, 12: 1}
    assert len(paper_subgraphs(graph)) == 440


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
