"""gisdsl's Table 1 beside the published one: a sampled grippers campaign with every
installed planner at the published 10 s timeout, n_ps 4-12.

    .venv/bin/python bench/table1.py [--sample 60 | --sample-per-nps K] [--planners all|a,b,...]
                                     [--db FILE] [--jobs 2] [--seed 1] [--clock wall|cpu]
                                     [--markdown] [--json]

Prints, per planner and n_ps, the percent solved with its Wilson 95 % interval and the number
of runs, gisdsl's measurement (`gisdsl`) beside the published value (`paper`, Table 1 of the
study, with the interval its number of situations gives). `--sample K` draws K situations
uniformly over every n_ps (default 60); `--sample-per-nps K` draws K at each n_ps, as Table 1
reports per n_ps (a uniform sample seldom draws n_ps = 12: 500 of the 47,500 situations have
it). The published planners map to the gisdsl backends popf, optic, tfd and nextflap (TFLAP's
successor); a planner that is not installed has only its published row. The results file (default build/table1/results.sqlite)
keeps every run: the same command again resumes, and prints the table at once when done.
`--markdown` prints the table as Markdown (for the README), `--json` everything as JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SITE = ROOT / "examples" / "custom_grippers.gis"
DB = ROOT / "build" / "table1" / "results.sqlite"


def machine() -> str:
    """The CPU model and the cores this process may use: what a measured table needs."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return f"{model}, {cores} cores, {platform.system()} {platform.release()}"


def cell_text(solved: int, runs: int) -> str:
    from gisdsl.report.qoi import wilson
    from gisdsl.report.tables import pct

    if not runs:
        return "–"
    low, high = wilson(solved, runs)
    return f"{pct(solved / runs)} [{pct(low)}–{pct(high)}] n={runs:,}"


def side_by_side(summary, nps, planners, per_nps: int | None = None):
    """A Grid: for each planner, the published row (when the study had it) and gisdsl's."""
    from gisdsl.report import published
    from gisdsl.report.tables import Grid

    paper_of = {backend: name for name, backend in published.BACKEND.items()}
    order = list(planners) + [b for b in published.BACKEND.values() if b not in planners]
    rows = []
    for backend in order:
        name = paper_of.get(backend)
        if name is not None:
            label = backend if name == backend else f"{backend} ({name} in the paper)"
            cells = [cell_text(published.solved(name, n), published.runs(n))
                     if n in published.PAIRS else "–" for n in nps]
            rows.append((label, "paper", *cells, cell_text(*published.overall(name))))
        if backend in planners:
            cells = [cell_text(summary.cell(backend, n).solved, summary.cell(backend, n).runs)
                     for n in (*nps, None)]
            rows.append((backend, "gisdsl", *cells))
        else:
            rows.append((backend, "gisdsl", "not installed", *(["–"] * len(nps))))
    best = [cell_text(summary.cell("virtual best", n).solved, summary.cell("virtual best", n).runs)
            for n in (*nps, None)]
    rows.append(("virtual best", "gisdsl", *best))
    return Grid("Table 1: % solved within the timeout [Wilson 95 %], n = runs",
                ("planner", "source", *(f"n_ps={n}" for n in nps), "all"), tuple(rows),
                f"paper: {published.SOURCE}; its intervals come from its numbers of situations "
                "(250 scenes x 141, 101, 55, 27, 14 pairs). gisdsl: "
                + (f"{per_nps} situations at each n_ps, drawn uniformly within it (its \"all\" "
                   "pools them, not in the site's proportions)" if per_nps else "a uniform sample"),
                "% solved [95 %] n", "n_ps")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--site", default=str(SITE))
    sampling = parser.add_mutually_exclusive_group()
    sampling.add_argument("--sample", type=int, default=None,
                          help="situations drawn uniformly over every n_ps [default: 60]")
    sampling.add_argument("--sample-per-nps", type=int, default=None, metavar="K",
                          help="K situations drawn uniformly at each n_ps (stratified)")
    parser.add_argument("--planners", default="all", help="`all` (the installed ones) or a list")
    parser.add_argument("--db", default=str(DB), help="results file (resumable)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--timeout", type=float, default=None,
                        help="seconds per run [default: the published 10]")
    parser.add_argument("--nps", default="4,6,8,10,12")
    parser.add_argument("--clock", choices=("wall", "cpu"), default="wall")
    parser.add_argument("--memory", type=int, default=None, help="MiB per planner run")
    parser.add_argument("--gpp", choices=("floor", "published"), default="floor",
                        help="the domain: floor-sound (default) or as published")
    parser.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    if args.sample is None and args.sample_per_nps is None:
        args.sample = 60
    for option, value in (("--sample", args.sample), ("--sample-per-nps", args.sample_per_nps)):
        if value is not None and value < 1:
            parser.error(f"{option} takes a number of situations of at least 1, not {value}")

    from rich.console import Console

    from gisdsl import __version__
    from gisdsl.campaign.executors import LocalExecutor
    from gisdsl.campaign.sites import choose_planners, prepare
    from gisdsl.check import load
    from gisdsl.campaign.store import Store
    from gisdsl.planners import backends
    from gisdsl.report import published
    from gisdsl.report.page import limit_note
    from gisdsl.report.qoi import summarise
    from gisdsl.report.tables import fitted_table, markdown_table

    names = tuple(p.strip() for p in args.planners.split(",") if p.strip())
    try:
        planners, left_out = choose_planners(names, with_left_out=True)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    nps = tuple(int(n) for n in args.nps.split(","))
    timeout = published.TIMEOUT if args.timeout is None else args.timeout
    campaign = prepare(load(args.site), planners=planners, nps=nps, scenes=published.SCENES,
                       seed=args.seed, timeout=timeout, sample=args.sample,
                       sample_per_nps=args.sample_per_nps, memory_mb=args.memory,
                       clock=args.clock, gpp=args.gpp, path=args.site)
    Path(args.db).parent.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    with Store(args.db) as store:
        try:
            stats = campaign.run(store, LocalExecutor(args.jobs))
        except KeyboardInterrupt:
            print(f"\ninterrupted: {store.count(campaign.id)} of {campaign.total} runs are "
                  f"stored in {args.db}; the same command resumes", file=sys.stderr)
            return 130
        runs = store.runs(campaign.id, plans=False)
    elapsed = time.monotonic() - t0
    summary = summarise(runs, planners, nps)
    grid = side_by_side(summary, nps, planners, args.sample_per_nps)
    near = limit_note(runs, planners, timeout, args.clock)
    versions = {p: backends()[p].version for p in planners}
    how = (f"sampled {args.sample_per_nps:,} at each n_ps, uniformly within it"
           if args.sample_per_nps else "sampled uniformly")
    head = [f"site {campaign.site} ({args.site}): {campaign.total // len(planners):,} situations "
            f"{how} (seed {args.seed}) of {campaign.population:,}, x "
            f"{len(planners)} planners = {campaign.total:,} runs; timeout {timeout:g} s "
            f"({args.clock} clock), --jobs {args.jobs}, the {args.gpp} domain",
            f"machine: {machine()}; gisdsl {__version__}; "
            + ", ".join(f"{p} {v}" for p, v in versions.items()),
            f"campaign {campaign.id} in {args.db}: {stats.ran} runs planned now, "
            f"{stats.skipped} stored before, {elapsed:.0f} s"]
    head += [f"not installed: {name} ({reason})" for name, reason in left_out]
    head += [f"n_ps = {n} has {size:,} situations, fewer than --sample-per-nps "
             f"{args.sample_per_nps}: every one is planned"
             for n, size in campaign.source.short_strata().items()]
    floor = floor_table(runs, planners)
    if args.json:
        print(json.dumps({"head": head, "campaign": campaign.id, "planners": list(planners),
                          "gpp": args.gpp, "floor": floor,
                          "versions": versions, "sample": args.sample,
                          "sample_per_nps": args.sample_per_nps,
                          "drawn_by_nps": {str(n): k for n, k in
                                           campaign.source.drawn_by_nps().items()} or None,
                          "timeout": timeout,
                          "clock": args.clock, "machine": machine(),
                          "columns": list(grid.head), "rows": [list(r) for r in grid.rows],
                          "cells": summary.as_json(), "near_limit": near.as_json(),
                          "published": {"source": published.SOURCE, "table_1": {
                              p: {str(n): v for n, v in row.items()}
                              for p, row in published.TABLE_1.items()}}}, indent=2))
        return 0
    for line in head:
        print(line)
    print()
    if args.markdown:
        print(markdown_table(grid))
        print()
        print(grid.note + ".")
    else:
        out = Console(width=None if sys.stdout.isatty() else 250, highlight=False)
        out.print(fitted_table(grid, out.width if sys.stdout.isatty() else None))
    print(near.text)
    print()
    for planner, row in floor.items():
        print(f"{planner}: {row['val_valid']} plans VAL accepts, {row['impossible']} of them "
              f"impossible on the floor; mean makespan of the solved {row['mean_makespan']}")
    return 0


def floor_table(runs, planners) -> dict:
    """Per planner: the plans VAL accepted, how many of them the floor check rejected
    (status impossible), and the mean makespan of the solved runs."""
    out = {}
    for planner in planners:
        mine = [r for r in runs if r.planner == planner]
        solved = [r.makespan for r in mine if r.status == "solved" and r.makespan is not None]
        out[planner] = {
            "val_valid": sum(r.val_ok is True for r in mine),
            "impossible": sum(r.status == "impossible" for r in mine),
            "solved": len(solved),
            "mean_makespan": round(sum(solved) / len(solved), 3) if solved else None}
    return out


if __name__ == "__main__":
    sys.exit(main())
