"""What `-no_mutex_with_additive_effects` (planners/lpg.py, SEARCH_OPTIONS) does to LPG-td:
the same problems planned with LPG-td's default search and with the option, side by side.

    .venv/bin/python bench/lpg_search.py [--timeout 10] [--seeds 1,2,3]
        [--sites examples/custom_grippers.gis,...] [--problems 4] [--published]

For each site, the problems are the main one and `--problems - 1` more with the first
quarter, half, ... of the steps done (the frontier after them is todo), each with every
seed. LPG gets its form (partial joins, the narrow form) of the floor-sound domain (or the
published one), is limited by CPU time, and each plan is judged by VAL and the floor check
as in a campaign. Prints per site: solved (valid) default / with the option, out of
problems x seeds, and the median CPU time ratio option ÷ default over the runs both solved
(below 1: faster).
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "bench"))

from smallest_domain import problems_of  # noqa: E402 - the same problems of each site

SITES = ("examples/custom_grippers.gis", "examples/product_a.gis",
         "examples/grippers_extended.gis", "examples/language/grippers.gis")


def run(site, done: frozenset, seed: int, timeout: float, published: bool, options: tuple):
    from gisdsl.planners import PlanTask, get_backend, lpg, run_task
    from gisdsl.planners.forms import compile_for

    pddl = compile_for(site, get_backend("lpg").capabilities, done=done, published=published)
    saved, lpg.SEARCH_OPTIONS = lpg.SEARCH_OPTIONS, options
    try:
        return run_task(PlanTask("lpg", pddl.domain, pddl.problem, timeout=timeout, seed=seed,
                                 clock="cpu", families=tuple(sorted(site.families.items()))))
    finally:
        lpg.SEARCH_OPTIONS = saved


def main() -> int:
    from gisdsl.check.load import load
    from gisdsl.planners import Status, lpg

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timeout", type=float, default=10.0)
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--sites", default=",".join(SITES))
    parser.add_argument("--problems", type=int, default=4)
    parser.add_argument("--published", action="store_true")
    args = parser.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    for path in args.sites.split(","):
        site = load(ROOT / path)
        counts, ratios, notes = {(): 0, lpg.SEARCH_OPTIONS: 0}, [], []
        total = 0
        for label, done in problems_of(site, args.problems):
            for seed in seeds:
                total += 1
                results = {opts: run(site, done, seed, args.timeout, args.published, opts)
                           for opts in counts}
                ok = {opts: r.status is Status.SOLVED for opts, r in results.items()}
                for opts in counts:
                    counts[opts] += ok[opts]
                if all(ok.values()) and all(r.cpu_time for r in results.values()):
                    ratios.append(results[lpg.SEARCH_OPTIONS].cpu_time / results[()].cpu_time)
                notes.append(f"{label} seed {seed}: " + ", ".join(
                    f"{r.status.value}" for r in results.values()))
        ratio = f"{statistics.median(ratios):.2f}" if ratios else "-"
        print(f"{path}: solved default {counts[()]}/{total}, with the option "
              f"{counts[lpg.SEARCH_OPTIONS]}/{total}; median CPU ratio option/default {ratio}")
        for note in notes:
            print("   ", note, "(default, option)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
