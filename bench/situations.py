"""Benchmark of the step-set pairs: the published algorithms as written against the exact ones.

    .venv/bin/python bench/situations.py

1. The 12-step grippers process of the language reference, for n_ps in {4, 6, 8, 10, 12}:
   the published pairs whose sets are parent-closed must be exactly the exact pairs whose D
   holds the published start (Definition 5: the start vertex is in every sub-graph); the
   others are counted as unreachable. Prints the time of each method and the ratio.
2. The same process with every join cut to its first parent: there the published pairs must
   be exactly those exact pairs.
3. examples/custom_grippers.gis, the published site (13 steps): as 1, in full.
4. examples/grippers_extended.gis (25 steps). Algorithm 1 runs in full (167,984 sub-graphs);
   the literal quadratic Algorithm 2 would compare 2.8e10 pairs of sub-graphs for each n_ps,
   so it runs on a seeded sample of first sub-graphs and its full time is extrapolated (said
   so in the output). Agreement is checked in full all the same: the closed published pairs
   are the exact pairs exactly when every ideal is a published sub-graph. Target ratio:
   >= 100x.
5. The pair counts of a 60-step graph of 10 interleaved chains with joins (target: < 1 s).

Prints sizes and ratios; asserts only that the pairs agree, never a time.
"""

from __future__ import annotations

import random
import sys
import time
from pathlib import Path

import networkx as nx

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

from gisdsl.situations.graph import is_closed, process_graph  # noqa: E402
from gisdsl.situations.stepsets import (VIRTUAL_ROOT, PairTable, Poset, exact_pairs,  # noqa: E402
                                        paper_pairs, paper_subgraphs, published_start)

NPS = (4, 6, 8, 10, 12)


def example_graph(name: str) -> nx.DiGraph | None:
    example = ROOT / "examples" / name
    if not example.is_file():
        return None
    try:
        from gisdsl.check import load

        scenario = load(example).scenario
    except ModuleNotFoundError:
        from gisdsl.parse import parse_file

        scenario = parse_file(example)
    return process_graph(scenario)


def from_start(graph: nx.DiGraph, pairs) -> set:
    """The exact pairs the published method can yield: those whose D holds its start."""
    start = published_start(graph)
    return {p for p in pairs if start == VIRTUAL_ROOT or start in p.done}


def grippers_graph(corners: int = 4) -> tuple[nx.DiGraph, str]:
    """The process of the language reference's grippers (12 steps with four corners)."""
    g = nx.DiGraph(name=f"grippers of the language reference ({corners} corners)")
    g.add_edges_from([(("base", "step1"), ("profile_big1", "step1")), (("base", "step1"), ("profile_big2", "step1"))])
    for c in range(1, corners + 1):
        for p in ("profile_big1", "profile_big2"):
            g.add_edge((p, "step1"), (f"corner{c}", "step1"))
        g.add_edge((f"corner{c}", "step1"), (f"corner{c}", "step2"))
        g.add_edge((f"corner{c}", "step2"), ("base", "step2"))
    return g, g.graph["name"]


def interleaved_chains(chains: int = 10, length: int = 6) -> nx.DiGraph:
    """Chain c's even steps also wait for the step before of chain c - 1 (a join)."""
    g = nx.DiGraph()
    for c in range(chains):
        for k in range(1, length):
            g.add_edge((f"part{c}", f"step{k - 1}"), (f"part{c}", f"step{k}"))
            if c and k % 2 == 0:
                g.add_edge((f"part{c - 1}", f"step{k - 1}"), (f"part{c}", f"step{k}"))
    return g


def without_joins(graph: nx.DiGraph) -> nx.DiGraph:
    tree = nx.DiGraph()
    tree.add_nodes_from(graph)
    for v in graph:
        parents = list(graph.predecessors(v))
        if parents:
            tree.add_edge(parents[0], v)
    return tree


def best_of(fn, repeat: int) -> tuple[float, object]:
    best, result = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t)
    return best, result


def paper_all(graph):
    subgraphs = paper_subgraphs(graph)  # Algorithm 1, once
    return {n: list(paper_pairs(graph, n, subgraphs)) for n in NPS}  # Algorithm 2, per n_ps


def exact_all(graph):
    poset = Poset(graph)
    return {n: list(exact_pairs(poset, n)) for n in NPS}


def counts_all(graph):
    table = PairTable(graph)
    return {n: table.count(n) for n in NPS}


def compare(graph: nx.DiGraph, title: str, repeat: int = 5) -> None:
    print(f"\n== {title}: {graph.number_of_nodes()} steps, {graph.number_of_edges()} edges, "
          f"{len(paper_subgraphs(graph))} published sub-graphs")
    t_paper, paper = best_of(lambda: paper_all(graph), max(1, repeat // 2))
    t_exact, exact = best_of(lambda: exact_all(graph), repeat)
    t_count, counts = best_of(lambda: counts_all(graph), repeat)
    print(f"published start: {'a virtual root (several start steps)' if published_start(graph) == VIRTUAL_ROOT else published_start(graph)}")
    print(f"{'n_ps':>5} {'paper':>8} {'closed':>8} {'exact':>8} {'D∋start':>8} {'counted':>8} {'unreachable':>12}")
    for n in NPS:
        closed = {p for p in paper[n] if is_closed(graph, p.done) and is_closed(graph, p.final)}
        assert closed == from_start(graph, exact[n]), f"n_ps={n}: the published closed pairs differ from the exact ones"
        assert counts[n] == len(exact[n])
        print(f"{n:>5} {len(paper[n]):>8} {len(closed):>8} {len(exact[n]):>8} {len(from_start(graph, exact[n])):>8} {counts[n]:>8} "
              f"{len(paper[n]) - len(closed):>12}")
    print(f"published (Algorithm 1 + Algorithm 2 for each n_ps): {t_paper * 1e3:9.2f} ms")
    print(f"exact enumeration of the pairs:                    {t_exact * 1e3:9.2f} ms   "
          f"ratio {t_paper / t_exact:7.1f}x")
    print(f"exact counting of the pairs:                       {t_count * 1e3:9.2f} ms   "
          f"ratio {t_paper / t_count:7.1f}x")


def compare_sampled(graph: nx.DiGraph, title: str, sample: int = 40, seed: int = 1) -> None:
    """For graphs where the literal Algorithm 2 cannot finish: Algorithm 1 in full, Algorithm 2
    on `sample` first sub-graphs, its full time extrapolated."""
    print(f"\n== {title}: {graph.number_of_nodes()} steps, {graph.number_of_edges()} edges")
    t_alg1, subgraphs = best_of(lambda: paper_subgraphs(graph), 1)
    t_exact, exact = best_of(lambda: exact_all(graph), 2)
    t_count, counts = best_of(lambda: counts_all(graph), 3)
    start = published_start(graph)
    ideal_sets = [p.final for p in exact_pairs(graph, 1)] + [frozenset()]
    family = set(subgraphs)
    closed = sum(1 for s in subgraphs if is_closed(graph, s))
    assert all(i in family for i in ideal_sets if start == VIRTUAL_ROOT or start in i), \
        "an ideal is missing from the published sub-graphs"
    print(f"Algorithm 1: {len(subgraphs):,} sub-graphs in {t_alg1:.1f} s, of which {closed:,} are "
          "parent-closed (every ideal among them, so the closed published pairs are the exact pairs)")

    rng = random.Random(seed)
    firsts = rng.sample(subgraphs, min(sample, len(subgraphs)))  # a uniform sample, for the time
    t = time.perf_counter()
    for n in NPS:
        for first in firsts:  # the inner loop of Algorithm 2, literally
            [s for s in subgraphs if len(s) == len(first) + n and first <= s]
    t_alg2 = (time.perf_counter() - t) * len(subgraphs) / len(firsts)
    total = t_alg1 + t_alg2

    closed_firsts = rng.sample([s for s in subgraphs if is_closed(graph, s)], min(sample, closed))
    for n in NPS:  # the same loop on closed first sub-graphs: its closed answers are the exact F
        by_done: dict[frozenset, set] = {}
        for p in from_start(graph, exact[n]):
            by_done.setdefault(p.done, set()).add(p.final)
        for first in closed_firsts:
            seconds = {s for s in subgraphs if len(s) == len(first) + n and first <= s and is_closed(graph, s)}
            assert seconds == by_done.get(first, set()), f"n_ps={n}: Algorithm 2 disagrees with the exact pairs"
    print(f"Algorithm 2 timed on {len(firsts)} first sub-graphs drawn at random, extrapolated to all: "
          f"{t_alg2:,.0f} s (~{t_alg2 / 3600:.1f} h) for the five n_ps")
    print(f"Algorithm 2 on {len(closed_firsts)} closed first sub-graphs: its closed second sub-graphs "
          "are exactly the exact F of that D, for every n_ps")
    print(f"{'n_ps':>5} {'exact pairs':>12}")
    for n in NPS:
        assert counts[n] == len(exact[n])
        print(f"{n:>5} {len(exact[n]):>12,}")
    print(f"published (Algorithm 1 + extrapolated Algorithm 2): {total:12,.1f} s")
    print(f"exact enumeration of the pairs:                     {t_exact:12.3f} s   ratio {total / t_exact:12,.0f}x")
    print(f"exact counting of the pairs:                        {t_count:12.4f} s   ratio {total / t_count:12,.0f}x")


def main() -> None:
    quick = "--quick" in sys.argv
    graph, name = grippers_graph()
    compare(graph, name)

    tree = without_joins(graph)
    subgraphs = paper_subgraphs(tree)
    same = all(set(paper_pairs(tree, n, subgraphs)) == from_start(tree, exact_pairs(tree, n)) for n in NPS)
    assert same, "without joins the published method must give the exact pairs whose D holds its start"
    print(f"\n== the same with every join cut to its first parent: the published pairs are the exact "
          f"pairs whose D holds its start, for every n_ps ({sum(len(list(exact_pairs(tree, n))) for n in NPS)} "
          "exact pairs)")

    published = example_graph("custom_grippers.gis")
    if published is not None:
        compare(published, "examples/custom_grippers.gis (the published site)", repeat=2)

    extended = example_graph("grippers_extended.gis")
    if extended is None:
        print("\n(examples/grippers_extended.gis is not there: skipped)")
    elif quick:
        print("\n(--quick: examples/grippers_extended.gis skipped; its Algorithm 1 alone takes a few seconds)")
    else:
        compare_sampled(extended, "examples/grippers_extended.gis")

    chains = interleaved_chains()
    t, counts = best_of(lambda: counts_all(chains), 3)
    print(f"\n== 60-step graph, 10 interleaved chains with joins ({chains.number_of_edges()} edges)")
    for n in NPS:
        print(f"  n_ps = {n:>2}: {counts[n]:>22,} pairs")
    print(f"counted in {t * 1e3:.1f} ms (target < 1000 ms)")


if __name__ == "__main__":
    main()
