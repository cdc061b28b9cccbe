"""How much a campaign adds to the planners' own time.

    .venv/bin/python bench/campaign_overhead.py [--sample 24] [--jobs 2] [--planners ...]

Runs a sampled campaign on examples/grippers_extended.gis (into a temporary results file) and
prints

    overhead = wall time / (sum of planner wall times / jobs)      target <= 1.05

where the wall time is that of `Campaign.run` (the pool's start included, the interpreter's
and the site's loading not) and a planner's wall time is the one its backend measured. The
second ratio divides by the workers' time in `run_task` instead: it leaves out what each task
spends around its planner (writing the files, running VAL) and so shows the campaign's own
share (dispatch, problem writing, storing).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SITE = ROOT / "examples" / "grippers_extended.gis"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--site", default=str(SITE))
    parser.add_argument("--sample", type=int, default=24)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--timeout", type=float, default=10.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--planners", default=None, help="comma-separated [default: installed]")
    args = parser.parse_args()

    from gisdsl.campaign.executors import LocalExecutor
    from gisdsl.campaign.sites import choose_planners, prepare
    from gisdsl.campaign.store import Store

    t0 = time.monotonic()
    from gisdsl.check import load

    site = load(args.site)
    planners = choose_planners(args.planners.split(",") if args.planners else None)
    campaign = prepare(site, planners=planners, nps=(4, 6, 8, 10, 12), scenes=250,
                       seed=args.seed, timeout=args.timeout, sample=args.sample)
    prepared = time.monotonic() - t0
    with tempfile.TemporaryDirectory() as folder, Store(Path(folder) / "bench.sqlite") as store:
        stats = campaign.run(store, LocalExecutor(args.jobs))
        runs = store.runs(campaign.id)

    by_planner: dict[str, list[float]] = {}
    for r in runs:
        by_planner.setdefault(r.planner, []).append(r.wall_time or 0.0)
    print(f"site {site.scenario.name}: {args.sample} situations x {len(planners)} planners = "
          f"{stats.ran} runs, --jobs {args.jobs}, timeout {args.timeout:g} s")
    print(f"loading, compiling, drawing scenes: {prepared:.2f} s (not counted)")
    for planner, times in by_planner.items():
        print(f"  {planner:<8} {len(times):4d} runs, planner time {sum(times):8.2f} s "
              f"(mean {sum(times) / len(times):.3f} s)")
    print(f"wall time of the campaign:     {stats.wall_time:8.2f} s")
    print(f"planner time / jobs:           {stats.planner_time / args.jobs:8.2f} s")
    print(f"task time (run_task) / jobs:   {stats.task_time / args.jobs:8.2f} s")
    print(f"overhead ratio (planner time): {stats.overhead:8.3f}   (target <= 1.05)")
    print(f"overhead ratio (task time):    {stats.campaign_overhead:8.3f}")
    return 0 if stats.overhead is not None and stats.overhead <= 1.05 else 1


if __name__ == "__main__":
    sys.exit(main())
