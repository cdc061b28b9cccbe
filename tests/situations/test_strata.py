"""Stratified samples: k situations of each n_ps, drawn uniformly within it by the sampler of
`SituationSet.sample`, reproducibly, without listing the situations they are drawn from."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

from hypothesis import given, settings, strategies as st

from gisdsl.check import load
from gisdsl.situations.graph import process_graph
from gisdsl.situations.problems import SituationSet

from situation_sites import dags

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@st.composite
def situation_sets(draw) -> SituationSet:
    """A random small process, some of its n_ps (one past it, at times) and a few scenes."""
    graph = draw(dags(max_vertices=8))
    nps = draw(st.lists(st.integers(1, len(graph) + 1), min_size=1, max_size=4, unique=True))
    return SituationSet(graph, nps, draw(st.integers(1, 4)))


def by_nps(situations) -> Counter:
    return Counter(s.n_ps for s in situations)


@given(situation_sets(), st.integers(1, 12), st.integers(0, 10**6))
@settings(max_examples=150, deadline=None)
def test_each_n_ps_gets_k_distinct_situations_of_its_own_or_all_it_has(space, k, seed):
    every = {s.id: s for s in space}
    drawn = space.sample_per_nps(k, seed)
    assert len({s.id for s in drawn}) == len(drawn)
    assert all(every[s.id] == s for s in drawn)  # real situations, whole
    sizes = {n: space.pair_count(n) * space.scenes for n in space.nps}
    assert by_nps(drawn) == Counter({n: min(k, size) for n, size in sizes.items() if size})
    assert space.sample_per_nps(k, seed) == drawn  # the same seed, the same list


@given(situation_sets(), st.integers(1, 12), st.integers(0, 10**6))
@settings(max_examples=100, deadline=None)
def test_other_seeds_draw_other_situations_where_a_stratum_has_more_than_k(space, k, seed):
    larger = [n for n in space.nps if space.pair_count(n) * space.scenes > k]
    draws = {frozenset(s.id for s in space.sample_per_nps(k, seed + i)) for i in range(20)}
    # a stratum of more than k has at least 2 subsets of k: 20 seeds all alike is <= 2^-19
    assert (len(draws) > 1) == bool(larger)


@given(situation_sets(), st.integers(1, 6), st.integers(0, 10**6))
@settings(max_examples=100, deadline=None)
def test_adding_an_n_ps_leaves_the_draws_of_the_others_as_they_were(space, k, seed):
    drawn = space.sample_per_nps(k, seed)
    for n in space.nps:
        alone = SituationSet(space.graph, [n], space.scenes).sample_per_nps(k, seed)
        assert alone == [s for s in drawn if s.n_ps == n]


def test_the_stratified_sample_of_the_published_site_is_the_one_it_was():
    """Resuming a campaign needs the same situations from every version."""
    graph = process_graph(load(EXAMPLES / "custom_grippers.gis").scenario)
    drawn = SituationSet(graph, [4, 6, 8, 10, 12], 250).sample_per_nps(2, seed=1)
    assert [s.id for s in drawn] == [
        "s226-n04-f06cee89deb7", "s231-n04-f8268775d322", "s044-n06-4ed89eeda9b4",
        "s022-n06-5f58a1252120", "s143-n08-c845aff37a72", "s213-n08-da219915fb2a",
        "s238-n10-989db0dae634", "s234-n10-e7f8d63ec9da", "s194-n12-8b6acafae757",
        "s136-n12-08e639b262f5"]


def test_a_stratified_sample_of_millions_of_situations_lists_none_of_them(monkeypatch):
    graph = process_graph(load(EXAMPLES / "grippers_extended.gis").scenario)
    space = SituationSet(graph, [4, 6, 8, 10, 12], 250)  # 9,308,000 situations

    def listed(*_args, **_kw):
        raise AssertionError("the sample listed the situations of a stratum")

    monkeypatch.setattr(SituationSet, "pairs", listed)
    monkeypatch.setattr(SituationSet, "__iter__", listed)
    drawn = space.sample_per_nps(5, seed=3)
    assert by_nps(drawn) == Counter({n: 5 for n in (4, 6, 8, 10, 12)})


def test_a_uniform_sample_seldom_draws_the_rare_n_ps_and_a_stratified_one_always_does():
    """The README's uniform sample of 60 drew no n_ps = 12 (500 of the 47,500 have it)."""
    graph = process_graph(load(EXAMPLES / "custom_grippers.gis").scenario)
    space = SituationSet(graph, [4, 6, 8, 10, 12], 250)
    assert by_nps(space.sample(60, seed=1))[12] == 0
    assert by_nps(space.sample_per_nps(12, seed=1)) == Counter({n: 12 for n in space.nps})

