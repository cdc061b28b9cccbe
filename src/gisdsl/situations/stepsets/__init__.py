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

One module per concern: `poset` (the pair and the bit-set view of the graph), `exact`, `paper`
(the published Algorithm 1 and 2, and the comparison with the exact method), `counting` (the
counts and the uniform sample).
"""

from __future__ import annotations

from typing import Iterator

import networkx as nx

from gisdsl.situations.stepsets.counting import (PairTable, count_pairs, distinct_ranks, pair_counts,
                                                 sample_pairs)
from gisdsl.situations.stepsets.exact import exact_pairs, ideals
from gisdsl.situations.stepsets.paper import (VIRTUAL_ROOT, Comparison, TooManySubgraphs,
                                              bfs_vertices, compare_methods, paper_pairs,
                                              paper_subgraphs, published_start,
                                              unclosed_subgraphs)
from gisdsl.situations.stepsets.poset import Poset, StepPair


def pairs(graph: nx.DiGraph, nps: int, method: str = "exact") -> Iterator[StepPair]:
    if method == "exact":
        return exact_pairs(graph, nps)
    if method == "paper":
        return paper_pairs(graph, nps)
    raise ValueError(f"unknown method {method!r}; use 'exact' or 'paper'")



__all__ = ["StepPair", "Poset", "ideals", "exact_pairs", "VIRTUAL_ROOT", "TooManySubgraphs",
           "published_start", "bfs_vertices", "paper_subgraphs", "paper_pairs", "Comparison",
           "unclosed_subgraphs", "compare_methods", "PairTable", "pair_counts", "count_pairs", "distinct_ranks",
           "sample_pairs", "pairs"]
