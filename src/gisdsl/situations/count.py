"""The situations of a site counted (and, asked for, compared with the published method and
written): what `gisdsl situations` reports, as one object with its `as_json`.

The choices live here, not in the command: which method may run on this graph (the published
Algorithm 1 grows exponentially with the joins and its Algorithm 2 is quadratic in what it
grows, so past the limits below it is refused with a way out), how many scenes a count
stands for, and what the numbers need said about them.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Callable, Mapping, Sequence

import attrs
import networkx as nx

from gisdsl.diagnostics import plural
from gisdsl.check.site import Site
from gisdsl.situations.graph import StepKey, free_graph, step_text, topological_order
from gisdsl.situations.problems import (Situation, SituationSet, Written,
                                        write_problem_file_situations, write_situations)
from gisdsl.situations.scenes import SceneSet, draw_scenes
from gisdsl.situations.stepsets import (VIRTUAL_ROOT, Comparison, TooManySubgraphs,
                                        compare_methods, paper_subgraphs, published_start,
                                        unclosed_subgraphs)

# Past these sizes the published method takes minutes to hours: it is refused instead.
SUBGRAPH_LIMIT = 300_000
PAIRING_LIMIT = 50_000_000


# Counts with more digits than this are shown rounded (`count_text`); --json keeps them exact.
SHOWN_DIGITS = 24


def count_text(n: int) -> str:
    """A count as a table shows it: `1,234,567`; past SHOWN_DIGITS digits `≈ 1.235e+10,413`
    (10,000 chains of ten steps have a count of 10,414 digits, which tells a reader nothing
    and which Python will not even print by default)."""
    if n < 10 ** SHOWN_DIGITS:
        return f"{n:,}"
    exponent = int((n.bit_length() - 1) * 0.30102999566398120)  # log10(2), at most 1 low
    if n >= 10 ** (exponent + 1):
        exponent += 1
    mantissa = n // 10 ** (exponent - 3)  # four digits, without printing n
    return f"≈ {mantissa // 1000}.{mantissa % 1000:03d}e+{exponent:,}"


class Refused(ValueError):
    """A count or a write this stage will not do, with `hint`: how to ask instead."""

    def __init__(self, message: str, hint: str | None = None):
        super().__init__(message)
        self.hint = hint


def _listed(steps, order: Sequence[StepKey]) -> list[str]:
    return [step_text(k) for k in order if k in steps]


def _lacking_json(lacking: Mapping[StepKey, Sequence[StepKey]]) -> dict[str, list[str]]:
    return {step_text(v): [step_text(q) for q in ps] for v, ps in lacking.items()}


def comparison_json(c: Comparison, order: Sequence[StepKey]) -> dict:
    """One n_ps of the comparison, steps in process order."""
    return {"n_ps": c.nps, "paper": c.paper, "exact": c.exact, "common": c.common,
            "unreachable": [{"done": _listed(p.done, order), "final": _listed(p.final, order),
                             "lacking": _lacking_json(lacking)} for p, lacking in c.unreachable],
            "missed": [{"done": _listed(p.done, order), "final": _listed(p.final, order)}
                       for p in c.missed]}


@attrs.frozen
class Published:
    """The published Algorithm 1's sub-graphs of a graph, grown from Definition 5's `start`,
    and whether its Algorithm 2 can pair them all for the n_ps asked (`pairable`)."""

    start: StepKey
    subgraphs: tuple[frozenset, ...]
    pairings: int  # the pairs Algorithm 2 compares: sub-graphs squared, per n_ps

    @property
    def pairable(self) -> bool:
        return self.pairings <= PAIRING_LIMIT


def published_method(graph: nx.DiGraph, nps: Sequence[int], method: str,
                     compare: bool) -> Published | None:
    """Algorithm 1's sub-graphs when the published method runs (`method` paper, or a
    comparison); `Refused` when it would take hours here."""
    if method != "paper" and not compare:
        return None
    free = free_graph(graph)
    start = published_start(free)
    try:
        subgraphs = paper_subgraphs(free, start, limit=SUBGRAPH_LIMIT)
    except TooManySubgraphs as exc:
        raise Refused(f"{exc}, and its Algorithm 2 compares every two of them",
                      hint="use --method exact (the default): it gives every pair an execution "
                           "reaches") from None
    found = Published(start, tuple(subgraphs), len(subgraphs) ** 2 * len(nps))
    if method == "paper" and not found.pairable:
        raise Refused(f"the published Algorithm 2 would compare {found.pairings:,} pairs of its "
                      f"{len(subgraphs):,} sub-graphs here, which takes hours",
                      hint="use --method exact (the default); --compare still lists the "
                           "sub-graphs no execution reaches")
    return found


def choose_scenes(site: Site | None, scenes: int, seed: int, count_only: bool,
                  ) -> tuple[SceneSet | None, int, str | None]:
    """(the scenes drawn, how many a pair is multiplied by, a note on them). A problem file
    keeps its own scene; a count only draws nothing and multiplies by what was asked."""
    if site is None:
        return None, 1, "a problem file keeps its own scene: one scene per pair"
    if count_only:
        return None, scenes, None
    drawn = draw_scenes(site, scenes, seed)
    note = (f"the site has only {len(drawn)} distinct scenes; asked for {scenes}"
            if drawn.short else None)
    return drawn, len(drawn), note


def _nps_note(space: SituationSet, graph: nx.DiGraph) -> str | None:
    room = space.free.number_of_nodes()
    beyond = [n for n in space.nps if n > room]
    if not beyond:
        return None
    left = " left to do" if space.base or room < graph.number_of_nodes() else ""
    return (f"no pair has n_ps = {', '.join(map(str, beyond))}: the process has only "
            f"{plural(room, 'step')}{left}, so n_ps is at most {room}")


@attrs.frozen
class SituationCount:
    """The situations of one graph: pairs and problems per n_ps, the scenes they stand for,
    what needs saying about them, and (asked for) the comparison with the published method
    and the files written. `seconds` is the time to count, `load_seconds` to read the file."""

    file: str
    nps: tuple[int, ...]  # as asked (the manifest keeps them so)
    graph: nx.DiGraph = attrs.field(eq=False, repr=False)
    space: SituationSet = attrs.field(eq=False, repr=False)
    seed: int
    scenes_requested: int
    scene_count: int
    scene_set: SceneSet | None = attrs.field(eq=False, repr=False)
    published: Published | None = attrs.field(eq=False, repr=False)
    sample: int | None
    notes: tuple[str, ...]
    comparisons: tuple[Comparison, ...]
    unclosed: tuple[tuple[frozenset, dict], ...] | None
    seconds: float
    load_seconds: float
    written: Written | None = None

    @property
    def method(self) -> str:
        return self.space.method

    @property
    def counts(self) -> dict[int, int]:
        return self.space.pair_counts()

    @property
    def total(self) -> int:
        return self.space.size

    @property
    def order(self) -> list[StepKey]:
        return topological_order(self.graph)

    @property
    def start(self) -> StepKey | None:
        return None if self.published is None else self.published.start

    def chosen(self) -> list[Situation]:
        """The situations to write: the sample (drawn uniformly, seeded), or every one."""
        return self.space.sample(self.sample, self.seed) if self.sample else list(self.space)

    def as_json(self) -> dict:
        start, order = self.start, self.order
        return {
            "ok": True, "file": self.file, "method": self.method, "seed": self.seed,
            "steps": self.graph.number_of_nodes(),
            "published_start": None if start in (None, VIRTUAL_ROOT) else step_text(start),
            "precedence": self.graph.graph.get("precedence"),
            "scenes": self.scene_count, "scenes_requested": self.scenes_requested,
            "distinct_scenes": self.scene_set.distinct if self.scene_set else None,
            "pairs": {str(n): c for n, c in self.counts.items()},
            "problems": {str(n): c * self.scene_count for n, c in self.counts.items()},
            "total": self.total, "sample": self.sample, "seconds": round(self.seconds, 4),
            "load_seconds": round(self.load_seconds, 4), "note": "; ".join(self.notes) or None,
            "written": None if self.written is None else self.written.as_json(),
            "compare": [comparison_json(c, order) for c in self.comparisons],
            "unclosed_subgraphs": None if self.unclosed is None else {
                "subgraphs": len(self.published.subgraphs), "unclosed": len(self.unclosed),
                "examples": [{"steps": _listed(sub, order), "lacking": _lacking_json(lacking)}
                             for sub, lacking in self.unclosed[:100]]},
        }


def count_situations(file: str, graph: nx.DiGraph, site: Site | None, *,
                     nps: Sequence[int], scenes: int,
                     seed: int, method: str = "exact", sample: int | None = None,
                     compare: bool = False, count_only: bool = False,
                     load_seconds: float = 0.0) -> SituationCount:
    """Count the situations of `graph` (a site's, with its `site`, or a problem file's, with
    None), and compare the methods when asked. `Refused` says what cannot be done."""
    started = time.perf_counter()
    published = published_method(graph, nps, method, compare)
    scene_set, scene_count, scene_note = choose_scenes(site, scenes, seed, count_only)
    space = SituationSet(graph, nps, scene_count, method,
                         subgraphs=published.subgraphs if published else None)
    notes = tuple(n for n in (scene_note, _nps_note(space, graph)) if n)
    total = space.size
    if sample and sample > total:
        raise Refused(f"--sample {sample} is more than the {total} situations",
                      hint=f"use --sample {total} or less")
    seconds = time.perf_counter() - started
    comparisons, unclosed = (), None
    if compare and published.pairable:
        comparisons = tuple(compare_methods(space.free, n, published.subgraphs) for n in nps)
    elif compare:
        unclosed = tuple(unclosed_subgraphs(space.free, published.subgraphs))
    return SituationCount(file, tuple(nps), graph, space, seed, scenes, scene_count, scene_set, published,
                          sample, notes, comparisons, unclosed, seconds, load_seconds)


def write_counted(count: SituationCount, site: Site | None, directory: str | Path,
                  time_scale: int | None = None, max_problems: int | None = None,
                  on_written: Callable[[Situation], None] | None = None) -> SituationCount:
    """Write the counted situations (the sample, or all) with the domain and the manifest;
    the count again, with `written`. `Refused` past `max_problems`."""
    many = count.sample or count.total
    if max_problems is not None and many > max_problems:
        raise Refused(f"-o would write {many:,} problems",
                      hint=f"--sample K writes K of them drawn uniformly; --max-problems {many} "
                           "writes them all")
    chosen = count.chosen()
    meta = {"method": count.method, "seed": count.seed, "nps": list(count.nps),
            "scenes_requested": count.scenes_requested, "scenes": count.scene_count,
            "sample": count.sample, "population": count.total}
    if site is None:
        written = write_problem_file_situations(Path(count.file), count.graph, chosen,
                                                directory, meta)
    else:
        written = write_situations(site, chosen, count.scene_set, directory, time_scale, meta,
                                   on_written=on_written)
    return attrs.evolve(count, written=written)


__all__ = ["SUBGRAPH_LIMIT", "PAIRING_LIMIT", "SHOWN_DIGITS", "count_text", "Refused", "Published", "published_method",
           "choose_scenes", "SituationCount", "count_situations", "write_counted",
           "comparison_json"]
