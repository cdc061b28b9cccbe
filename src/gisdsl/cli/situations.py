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
from rich.text import Text

from gisdsl.diagnostics import plural
from gisdsl.cli.output import (check_writable, console, fail, guarded, int_list, json_option,
                               load_site, print_json, sample_option, seed_option)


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
@seed_option
@click.option("--method", type=click.Choice(["exact", "paper"]), default="exact", show_default=True,
              help="exact: every pair of parent-closed sets; paper: the published Algorithms 1 and 2 as written.")
@sample_option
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
    from gisdsl.situations.count import Refused, count_situations, write_counted

    nps = int_list(nps_text, "--nps")
    if count_only and out_dir:
        fail("--count-only writes nothing", hint="leave out --count-only to write the problems with -o",
             as_json=as_json)
    if out_dir:
        check_writable(out_dir, as_json, folder=True)
    started = time.perf_counter()
    graph, site = load_graph(file, as_json, precedence)
    try:
        counted = count_situations(file, graph, site, nps=nps, scenes=scenes, seed=seed,
                                   method=method, sample=sample, compare=compare,
                                   count_only=count_only, load_seconds=time.perf_counter() - started)
        if out_dir:
            with _progress(counted.sample or counted.total, as_json or site is None) as advance:
                counted = write_counted(counted, site, out_dir, time_scale, max_problems,
                                        on_written=advance)
    except Refused as refused:
        fail(str(refused), hint=refused.hint, as_json=as_json)
    if as_json:
        print_json(counted.as_json())
    else:
        print_count(counted, console())


def _lacking(lacking) -> str:
    return "; ".join(f"{v[0]}.{v[1]} without {', '.join(f'{q[0]}.{q[1]}' for q in ps)}"
                     for v, ps in lacking.items())


def print_count(counted, out) -> None:
    """The counts as a table, then the notes, the comparison and what was written."""
    from rich.table import Table

    from gisdsl.situations.count import count_text

    graph, scene_count = counted.graph, counted.scene_count
    title = f"{graph.graph.get('name') or counted.file}: {plural(graph.number_of_nodes(), 'step')}, " \
            f"method {counted.method}"
    if graph.graph.get("precedence"):
        title += f", precedence read as {graph.graph['precedence']}"
    table = Table(title=title)
    table.add_column("n_ps", justify="right")
    table.add_column("step-set pairs", justify="right")
    table.add_column(f"problems (x {plural(scene_count, 'scene')})", justify="right")
    for n, c in counted.counts.items():
        table.add_row(str(n), count_text(c), count_text(c * scene_count))
    table.add_row("total", count_text(sum(counted.counts.values())), count_text(counted.total),
                  style="bold")
    out.print(table)
    for note in counted.notes:
        out.print(f"note: {note}", style="yellow")
    if counted.sample:
        out.print(f"sample: {counted.sample:,} of {count_text(counted.total)} situations, drawn uniformly "
                  f"(seed {counted.seed})")
    out.print(f"counted in {counted.seconds:.3f} s (the file loaded in {counted.load_seconds:.3f} s)")
    if counted.unclosed is not None:
        _print_unclosed(counted, out)
    for c in counted.comparisons:
        _print_comparison(c, counted.order, counted.start, out)
    written = counted.written
    if written is not None:
        domain = f", {written.domain.name}" if written.domain else " (the domain is the file's own)"
        out.print(f"wrote {len(written.problems):,} problems{domain} and the manifest into {written.directory}")


def _print_unclosed(counted, out) -> None:
    subgraphs, unclosed, order = counted.published.subgraphs, counted.unclosed, counted.order
    out.print()
    out.print(f"the published Algorithm 1 grows {len(subgraphs):,} sub-graphs; pairing them all (Algorithm 2) "
              f"would compare {counted.published.pairings:,} pairs, so only the sub-graphs are compared:")
    out.print(f"  {len(unclosed):,} of them hold a step without all its parents: no execution reaches "
              f"them, nor any pair that has one of them as D or F; {len(subgraphs) - len(unclosed):,} "
              "are parent-closed (the exact method's sets)")
    for sub, lacking in unclosed[:10]:
        out.print(f"    {_steps(sub, order)}")
        out.print(f"      {_lacking(lacking)}", style="red")


def _print_comparison(c, order, start, out) -> None:
    from gisdsl.situations.stepsets import VIRTUAL_ROOT

    out.print()
    out.print(Text.assemble((f"n_ps = {c.nps}", "bold"), f": paper {c.paper:,} pairs, exact "
                            f"{c.exact:,}, {c.common:,} in both"))
    if c.unreachable:
        out.print(f"  {len(c.unreachable):,} pairs of the published method hold a step without "
                  "all its parents (no execution reaches them):")
        for pair, lacking in c.unreachable[:10]:
            out.print(f"    D = {_steps(pair.done, order)}  F \\ D = {_steps(pair.todo, order)}")
            out.print(f"      {_lacking(lacking)}", style="red")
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
        out.print("  the two methods agree", style="green")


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
    from gisdsl.situations.graph import depths, graph_json, topological_order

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
        listed = graph_json(g)
        print_json({"ok": True, "name": listed.pop("name"), "output": out_file, **listed})
        return
    out = console()
    levels = max(depth.values(), default=-1) + 1
    out.print(Text.assemble(
        (str(g.graph.get("name") or file), "bold"),
        f": {plural(g.number_of_nodes(), 'step')}, {plural(g.number_of_edges(), 'edge')}, "
        f"{plural(levels, 'level')}" + (f" (0 to {levels - 1})" if levels > 1 else "")
        + (f"; precedence read as {g.graph['precedence']}" if g.graph.get("precedence") else "")))
    for d in range(max(depth.values(), default=-1) + 1):
        layer = [v for v in order if depth[v] == d]
        out.print(f"  {d}: " + ", ".join(f"{v[0]}.{v[1]}" for v in layer))
    if out_file:
        out.print(f"drew {out_file}")


COMMANDS = [situations, graph]
