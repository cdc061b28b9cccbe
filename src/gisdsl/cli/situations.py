"""`gisdsl situations`: how many situational problems a site has, and their files;
`gisdsl graph`: the picture of its process.

Both read a `.gis` site or a GPP problem file (`.pddl`), so that hand-written PDDL gets the
same treatment.
"""

from __future__ import annotations

import contextlib
import time
from pathlib import Path

import click

from gisdsl.diagnostics import plural
from gisdsl.cli.output import (check_writable, console, fail, guarded, int_list, json_option,
                               load_site, print_json)


# Algorithm 1's family grows exponentially with the joins, Algorithm 2 is quadratic in it: past
# these sizes the published method takes minutes to hours, and the command says so instead.
SUBGRAPH_LIMIT = 300_000
PAIRING_LIMIT = 50_000_000


# docs/gpp-domain.md (the precedence predicate): the two meanings of the same fact
precedence_option = click.option(
    "--precedence", type=click.Choice(["gisdsl", "published"]), default=None,
    help="How a problem file's process_step_precedence_typeK facts read: gisdsl (K parents, then the "
         "child they activate; the default) or published (the parent, then its K children).")


def _is_pddl(path: str) -> bool:
    return Path(path).suffix.lower() == ".pddl"


def load_graph(path: str, as_json: bool, precedence: str | None = None):
    """(graph, site); the site is None for a problem file.

    `precedence` is how a problem file's precedence facts read (None: gisdsl's encoding); a
    site has no such facts, so asking for a reading of one is an error rather than ignored."""
    from gisdsl.situations.graph import process_graph, read_problem_graph

    if not Path(path).is_file():
        fail(f"no such file: {path}", as_json=as_json)
    if _is_pddl(path):
        return read_problem_graph(path, precedence or "gisdsl"), None
    if precedence is not None:
        fail(f"--precedence reads the precedence facts of a problem file; {path} is a site",
             hint="a site's process comes from its `after` lists; leave out --precedence, or give "
                  "a .pddl problem file", as_json=as_json)
    site = load_site(path, as_json)
    return process_graph(site.scenario), site


@contextlib.contextmanager
def _progress(total: int, quiet: bool):
    """A progress bar on a terminal's stderr for long writes; nothing otherwise."""
    err = console(stderr=True)
    if quiet or total < 500 or not err.is_terminal:
        yield lambda _situation: None
        return
    from rich.progress import Progress

    with Progress(console=err, transient=True) as bar:
        task = bar.add_task("writing problems", total=total)
        yield lambda _situation: bar.advance(task)


def _steps(keys, order) -> str:
    """A set of steps as `{a.s1, b.s1}`, in process order; the empty set as `∅`."""
    listed = ", ".join(f"{k[0]}.{k[1]}" for k in order if k in keys)
    return f"{{{listed}}}" if listed else "∅"


@click.command("situations")
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--nps", "nps_text", default="4,6,8,10,12", show_default=True,
              help="The numbers of steps to do (n_ps), comma-separated.")
@click.option("--scenes", type=click.IntRange(min=1), default=250, show_default=True,
              help="Random scenes per step-set pair.")
@click.option("--seed", type=int, default=1, show_default=True, help="Seed of the scenes and of --sample.")
@click.option("--method", type=click.Choice(["exact", "paper"]), default="exact", show_default=True,
              help="exact: every pair of parent-closed sets; paper: the published Algorithms 1 and 2 as written.")
@click.option("--sample", type=click.IntRange(min=1), default=None,
              help="Only K situations, drawn uniformly from all scene x pair combinations.")
@click.option("-o", "--output", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Write domain.pddl, problems/<id>.pddl and manifest.csv / manifest.json into DIR.")
@click.option("--count-only", is_flag=True,
              help="Only count the pairs (no scenes are drawn; --scenes multiplies the counts).")
@click.option("--compare", is_flag=True,
              help="List where the published method and the exact one differ.")
@click.option("--time-scale", type=click.IntRange(min=1), default=None,
              help="Multiply every duration by N in the written problems (as `gisdsl compile`).")
@precedence_option
@click.option("--max-problems", type=click.IntRange(min=1), default=200_000, show_default=True,
              help="Refuse to write more problems than this with -o (use --sample, or raise it).")
@json_option
@guarded
def situations(file: str, nps_text: str, scenes: int, seed: int, method: str, sample: int | None,
               out_dir: str | None, count_only: bool, compare: bool, time_scale: int | None,
               precedence: str | None, max_problems: int, as_json: bool) -> None:
    """Count the situations of FILE (a .gis site or a GPP problem file) for each n_ps, and
    with -o write one problem per situation plus the domain and a manifest."""
    from rich.table import Table

    from gisdsl.situations.graph import free_graph, topological_order
    from gisdsl.situations.problems import SituationSet, write_problem_file_situations, write_situations
    from gisdsl.situations.scenes import draw_scenes
    from gisdsl.situations.stepsets import (VIRTUAL_ROOT, TooManySubgraphs, compare_methods, paper_subgraphs,
                                            published_start, unclosed_subgraphs)

    nps = int_list(nps_text, "--nps")
    if count_only and out_dir:
        fail("--count-only writes nothing", hint="leave out --count-only to write the problems with -o",
             as_json=as_json)
    if out_dir:
        check_writable(out_dir, as_json, folder=True)
    started = time.perf_counter()
    graph, site = load_graph(file, as_json, precedence)
    order = topological_order(graph)
    loaded = time.perf_counter() - started

    subgraphs, pairable, start = None, True, None
    if method == "paper" or compare:
        start = published_start(free_graph(graph))
        try:
            subgraphs = paper_subgraphs(free_graph(graph), start, limit=SUBGRAPH_LIMIT)
        except TooManySubgraphs as exc:
            fail(f"{exc}, and its Algorithm 2 compares every two of them",
                 hint="use --method exact (the default): it gives every pair an execution reaches",
                 as_json=as_json)
        pairable = len(subgraphs) ** 2 * len(nps) <= PAIRING_LIMIT
        if method == "paper" and not pairable:
            fail(f"the published Algorithm 2 would compare {len(subgraphs) ** 2 * len(nps):,} pairs of "
                 f"its {len(subgraphs):,} sub-graphs here, which takes hours",
                 hint="use --method exact (the default); --compare still lists the sub-graphs no "
                      "execution reaches", as_json=as_json)

    scene_set, scene_note = None, None
    if site is None:
        scene_count = 1
        scene_note = "a problem file keeps its own scene: one scene per pair"
    elif count_only:
        scene_count = scenes
    else:
        scene_set = draw_scenes(site, scenes, seed)
        scene_count = len(scene_set)
        if scene_set.short:
            scene_note = (f"the site has only {scene_count} distinct scenes; asked for {scenes}")
    space = SituationSet(graph, nps, scene_count, method, subgraphs=subgraphs)
    counts = space.pair_counts()
    total = space.size
    notes = [scene_note] if scene_note else []
    room = space.free.number_of_nodes()
    beyond = [n for n in nps if n > room]
    if beyond:
        left = "left to do" if space.base or room < graph.number_of_nodes() else ""
        notes.append(f"no pair has n_ps = {', '.join(map(str, beyond))}: the process has only "
                     f"{plural(room, 'step')}{' ' + left if left else ''}, so n_ps is at most {room}")
    if sample and sample > total:
        fail(f"--sample {sample} is more than the {total} situations", hint=f"use --sample {total} or less",
             as_json=as_json)
    elapsed = time.perf_counter() - started - loaded

    comparisons = [compare_methods(space.free, n, subgraphs) for n in nps] if compare and pairable else []
    unclosed = unclosed_subgraphs(space.free, subgraphs) if compare and not pairable else None
    written = None
    if out_dir and (sample or total) > max_problems:
        fail(f"-o would write {sample or total:,} problems", as_json=as_json,
             hint=f"--sample K writes K of them drawn uniformly; --max-problems {sample or total} "
                  "writes them all")
    if out_dir:
        chosen = space.sample(sample, seed) if sample else list(space)
        meta = {"method": method, "seed": seed, "nps": list(nps), "scenes_requested": scenes,
                "scenes": scene_count, "sample": sample, "population": total}
        if site is None:
            written = write_problem_file_situations(Path(file), graph, chosen, out_dir, meta)
        else:
            with _progress(len(chosen), as_json) as advance:
                written = write_situations(site, chosen, scene_set, out_dir, time_scale, meta,
                                           on_written=advance)

    if as_json:
        print_json({
            "ok": True, "file": file, "method": method, "seed": seed, "steps": graph.number_of_nodes(),
            "published_start": None if start in (None, VIRTUAL_ROOT) else f"{start[0]}.{start[1]}",
            "precedence": graph.graph.get("precedence"),
            "scenes": scene_count, "scenes_requested": scenes,
            "distinct_scenes": scene_set.distinct if scene_set else None,
            "pairs": {str(n): c for n, c in counts.items()},
            "problems": {str(n): c * scene_count for n, c in counts.items()},
            "total": total, "sample": sample, "seconds": round(elapsed, 4), "load_seconds": round(loaded, 4),
            "note": "; ".join(notes) or None,
            "written": None if written is None else {
                "directory": str(written.directory), "problems": len(written.problems),
                "manifest_csv": str(written.manifest_csv), "manifest_json": str(written.manifest_json)},
            "compare": [{
                "n_ps": c.nps, "paper": c.paper, "exact": c.exact, "common": c.common,
                "unreachable": [{"done": [f"{k[0]}.{k[1]}" for k in order if k in p.done],
                                 "final": [f"{k[0]}.{k[1]}" for k in order if k in p.final],
                                 "lacking": {f"{v[0]}.{v[1]}": [f"{q[0]}.{q[1]}" for q in ps]
                                             for v, ps in lacking.items()}}
                                for p, lacking in c.unreachable],
                "missed": [{"done": [f"{k[0]}.{k[1]}" for k in order if k in p.done],
                            "final": [f"{k[0]}.{k[1]}" for k in order if k in p.final]} for p in c.missed],
            } for c in comparisons],
            "unclosed_subgraphs": None if unclosed is None else {
                "subgraphs": len(subgraphs), "unclosed": len(unclosed),
                "examples": [{"steps": [f"{k[0]}.{k[1]}" for k in order if k in sub],
                              "lacking": {f"{v[0]}.{v[1]}": [f"{q[0]}.{q[1]}" for q in ps]
                                          for v, ps in lacking.items()}} for sub, lacking in unclosed[:100]]},
        })
        return

    out = console()
    title = f"{graph.graph.get('name') or file}: {plural(graph.number_of_nodes(), 'step')}, method {method}"
    if graph.graph.get("precedence"):
        title += f", precedence read as {graph.graph['precedence']}"
    table = Table(title=title)
    table.add_column("n_ps", justify="right")
    table.add_column("step-set pairs", justify="right")
    table.add_column(f"problems (x {plural(scene_count, 'scene')})", justify="right")
    for n, c in counts.items():
        table.add_row(str(n), f"{c:,}", f"{c * scene_count:,}")
    table.add_row("total", f"{sum(counts.values()):,}", f"{total:,}", style="bold")
    out.print(table)
    for note in notes:
        out.print(f"[yellow]note: {note}[/yellow]")
    if sample:
        out.print(f"sample: {sample:,} of {total:,} situations, drawn uniformly (seed {seed})")
    out.print(f"counted in {elapsed:.3f} s (the file loaded in {loaded:.3f} s)")
    if unclosed is not None:
        out.print()
        out.print(f"the published Algorithm 1 grows {len(subgraphs):,} sub-graphs; pairing them all (Algorithm 2) "
                  f"would compare {len(subgraphs) ** 2 * len(nps):,} pairs, so only the sub-graphs are compared:")
        out.print(f"  {len(unclosed):,} of them hold a step without all its parents: no execution reaches "
                  f"them, nor any pair that has one of them as D or F; {len(subgraphs) - len(unclosed):,} "
                  "are parent-closed (the exact method's sets)")
        for sub, lacking in unclosed[:10]:
            why = "; ".join(f"{v[0]}.{v[1]} without {', '.join(f'{q[0]}.{q[1]}' for q in ps)}"
                            for v, ps in lacking.items())
            out.print(f"    {_steps(sub, order)}")
            out.print(f"      [red]{why}[/red]")
    for c in comparisons:
        out.print()
        out.print(f"[bold]n_ps = {c.nps}[/bold]: paper {c.paper:,} pairs, exact {c.exact:,}, "
                  f"{c.common:,} in both")
        if c.unreachable:
            out.print(f"  {len(c.unreachable):,} pairs of the published method hold a step without "
                      "all its parents (no execution reaches them):")
            for pair, lacking in c.unreachable[:10]:
                why = "; ".join(f"{v[0]}.{v[1]} without {', '.join(f'{q[0]}.{q[1]}' for q in ps)}"
                                for v, ps in lacking.items())
                out.print(f"    D = {_steps(pair.done, order)}  F \\ D = {_steps(pair.todo, order)}")
                out.print(f"      [red]{why}[/red]")
            if len(c.unreachable) > 10:
                out.print(f"    ... and {len(c.unreachable) - 10:,} more (--json lists them all)")
        if c.missed:
            out.print(f"  {len(c.missed):,} exact pairs the published method does not yield"
                      + (f" (its start {start[0]}.{start[1]} is in every sub-graph, so in every D):"
                         if start != VIRTUAL_ROOT else ":"))
            for pair in c.missed[:10]:
                out.print(f"    D = {_steps(pair.done, order)}  F \\ D = {_steps(pair.todo, order)}")
            if len(c.missed) > 10:
                out.print(f"    ... and {len(c.missed) - 10:,} more (--json lists them all)")
        if not c.unreachable and not c.missed:
            out.print("  [green]the two methods agree[/green]")
    if written is not None:
        domain = f", {written.domain.name}" if written.domain else " (the domain is the file's own)"
        out.print(f"wrote {len(written.problems):,} problems{domain} and the manifest into {written.directory}")


@click.command("graph")
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("-o", "--output", "out_file", type=click.Path(dir_okay=False), default=None,
              help="Draw into FILE: .png, .svg or .pdf (matplotlib), or .dot (graphviz text).")
@precedence_option
@json_option
@guarded
def graph(file: str, out_file: str | None, precedence: str | None, as_json: bool) -> None:
    """The dependency graph of the process steps of FILE (a .gis site or a GPP problem file):
    listed by depth, or drawn left to right with -o."""
    from gisdsl.situations.draw import draw_graph
    from gisdsl.situations.graph import depths, topological_order

    if out_file and Path(out_file).suffix.lower() not in (".png", ".svg", ".pdf", ".dot"):
        fail(f"cannot draw into {out_file}", hint="name a .png, .svg, .pdf or .dot file", as_json=as_json)
    if out_file:
        check_writable(out_file, as_json)
    g, _ = load_graph(file, as_json, precedence)
    depth = depths(g)
    order = topological_order(g)
    if out_file:
        draw_graph(g, out_file)
    if as_json:
        print_json({
            "ok": True, "name": g.graph.get("name"), "output": out_file, "precedence": g.graph.get("precedence"),
            "steps": [{"item": v[0], "step": v[1], "action": g.nodes[v].get("action"), "depth": depth[v],
                       "parents": [f"{p[0]}.{p[1]}" for p in g.predecessors(v)]} for v in order],
            "edges": [[f"{u[0]}.{u[1]}", f"{v[0]}.{v[1]}"] for u, v in g.edges],
            "start": [f"{k[0]}.{k[1]}" for k in order if k in g.graph.get("start", ())],
            "finish": [f"{k[0]}.{k[1]}" for k in order if k in g.graph.get("finish", ())],
            "done": [f"{k[0]}.{k[1]}" for k in order if k in g.graph.get("done", ())],
        })
        return
    out = console()
    levels = max(depth.values(), default=-1) + 1
    out.print(f"[bold]{g.graph.get('name') or file}[/bold]: {plural(g.number_of_nodes(), 'step')}, "
              f"{plural(g.number_of_edges(), 'edge')}, {plural(levels, 'level')}"
              + (f" (0 to {levels - 1})" if levels > 1 else "")
              + (f"; precedence read as {g.graph['precedence']}" if g.graph.get("precedence") else ""))
    for d in range(max(depth.values(), default=-1) + 1):
        layer = [v for v in order if depth[v] == d]
        out.print(f"  {d}: " + ", ".join(f"{v[0]}.{v[1]}" for v in layer))
    if out_file:
        out.print(f"drew {out_file}")


COMMANDS = [situations, graph]
