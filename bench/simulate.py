"""The simulator's own time as a share of the planners' time (issue 11; goal: under 5 %).

    .venv/bin/python bench/simulate.py [--site examples/custom_grippers.gis] [--runs 20]

After one warm-up run (seed 0, not counted: loading and compiling once per process), runs
`simulate_run` for seeds 1..N with noise and failures (the site's `execution` block,
or a default one when it has none) and the default planner, and prints

    share = simulator time / planner time

where the simulator's time is each run's wall time minus the time spent inside
`run_task` (the planner call with its isolation and VAL, exactly as `gisdsl plan` makes
it), and the planner time is either the planners' own wall times (as their backends
measured them) or the whole `run_task` time (files, isolation, VAL included).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SITE = ROOT / "examples" / "custom_grippers.gis"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--site", default=str(SITE))
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--planner", default="kairos")
    parser.add_argument("--timeout", type=float, default=10.0)
    parser.add_argument("--max-replans", type=int, default=40)
    args = parser.parse_args()

    import gisdsl.planners as planners
    from gisdsl.check import load
    from gisdsl.model import Execution, FailureRate, Noise
    from gisdsl.simulate.run import simulate_run

    site = load(args.site)
    scenario = site.scenario
    execution = scenario.execution or Execution(
        noise=(Noise("human", "lognormal", 0.3), Noise("robot", "normal", 0.1)),
        failures=(FailureRate("grasp", 0.1), FailureRate("connect", 0.05)))
    inside = [0.0]
    real_run_task = planners.run_task

    def timed_run_task(task, *a, **kw):
        t0 = time.perf_counter()
        try:
            return real_run_task(task, *a, **kw)
        finally:
            inside[0] += time.perf_counter() - t0

    planners.run_task = timed_run_task
    # one run first, not counted: a process pays once for loading the planner registry, the
    # templates and the site's compiled form (`simulate.run.prepare`), as a campaign
    # worker does for its many runs
    t0 = time.perf_counter()
    simulate_run(site, args.planner, seed=0, timeout=args.timeout,
                 max_replans=args.max_replans, execution=execution)
    warmup, inside[0] = time.perf_counter() - t0 - inside[0], 0.0
    total = planner = 0.0
    calls = actions = failures = completed = 0
    for seed in range(1, args.runs + 1):
        t0 = time.perf_counter()
        trace = simulate_run(site, args.planner, seed=seed, timeout=args.timeout,
                             max_replans=args.max_replans, execution=execution)
        total += time.perf_counter() - t0
        planner += trace.planner_seconds
        calls += len(trace.calls)
        actions += len(trace.executed)
        failures += trace.failures
        completed += trace.completed
    own = total - inside[0]
    print(f"site             {Path(args.site).name}, planner {args.planner}")
    print(f"runs             {args.runs} ({completed} completed), {calls} planner calls "
          f"({calls - args.runs} re-plans), {actions} actions executed, {failures} failures")
    print(f"wall             {total:.3f} s: run_task {inside[0]:.3f} s (planners' own "
          f"{planner:.3f} s), simulator {own:.3f} s ({1000 * own / max(1, calls):.2f} ms per "
          f"plan executed)")
    print(f"first run        {warmup:.3f} s of the simulator's own (loading, compiling; "
          f"not counted)")
    print(f"share            simulator / planners' own time = {100 * own / planner:.1f} %   "
          f"(goal < 5 %)")
    print(f"share            simulator / run_task time      = {100 * own / inside[0]:.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
