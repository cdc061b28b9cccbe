"""How reading, checking and compiling grow near the 100,000-step limit (issue 21).

For each shape of site and each size (12,500, 25,000, 50,000 and 100,000 steps), one fresh
process reads the file (parse), checks it, and compiles it (domain and main problem, as
`gisdsl compile` does), and says the CPU seconds of each stage and its peak memory. Printed:
the sizes, the CPU seconds, the microseconds per step, and the ratio of each size's time per
step to the smallest size's (1.0 throughout is linear growth; 2.0 at 8x the steps is what a
quadratic stage would reach much sooner). CPU time, not wall time, because the machine may be
shared; it prints and decides nothing.

Shapes (bench/long_sites.py): `block`, one step block over a range of items, ten steps each
(a file of a few hundred bytes); `lines`, one line per step, each item's first step after
the previous item's in groups of five (2.5 MB at 100,000 steps).

    .venv/bin/python bench/limits_growth.py            # both shapes, four sizes: minutes
    .venv/bin/python bench/limits_growth.py --quick    # 12,500 and 25,000 steps only
    .venv/bin/python bench/limits_growth.py --shape block
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

SIZES = (12_500, 25_000, 50_000, 100_000)
SHAPES = ("block", "lines")
STAGES = ("read", "check", "compile")


def site_text(shape: str, steps: int) -> str:
    from long_sites import block_site, limit_site

    return block_site(steps) if shape == "block" else limit_site(steps)


def measure(shape: str, steps: int) -> dict:
    """One size, in this process: the CPU seconds of each stage and the peak memory."""
    from gisdsl.check import Site, check
    from gisdsl.check.load import action_kinds_for
    from gisdsl.emit.pddl import compile_scenario
    from gisdsl.model import ActionKind
    from gisdsl.parse import parse_text
    from gisdsl.vocabulary import DEFAULT_DURATIONS, KIND_FAMILIES

    text = site_text(shape, steps)
    started = time.process_time()
    scenario = parse_text(text, f"{shape}.gis")
    read = time.process_time()
    # the built-in families and the file's own action line: no plugin is loaded or timed
    builtin = {f: ActionKind(f, f, DEFAULT_DURATIONS[f]) for f in KIND_FAMILIES}
    kinds, _ = action_kinds_for(scenario, builtin)
    warnings = check(scenario, kinds)
    checked = time.process_time()
    compiled = compile_scenario(Site.of(scenario, kinds, warnings))
    done = time.process_time()
    return {"shape": shape, "steps": len(scenario.steps), "bytes": len(text),
            "read": read - started, "check": checked - read, "compile": done - checked,
            "facts": compiled.init_facts,
            "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def in_a_fresh_process(shape: str, steps: int) -> dict:
    out = subprocess.run([sys.executable, __file__, "--one", shape, str(steps)],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def report(rows: list[dict]) -> None:
    first = rows[0]
    print(f"\n== {first['shape']}")
    print(f"{'steps':>8} {'kB':>6} {'facts':>10} {'peak MB':>8}  "
          + "  ".join(f"{s + ' s':>9} {'us/step':>7} {'ratio':>5}" for s in STAGES))
    for row in rows:
        cells = []
        for stage in STAGES:
            per_step = row[stage] / row["steps"] * 1e6
            base = first[stage] / first["steps"] * 1e6
            cells.append(f"{row[stage]:9.2f} {per_step:7.1f} {per_step / base:5.2f}")
        print(f"{row['steps']:8,d} {row['bytes'] / 1024:6.0f} {row['facts']:10,d} "
              f"{row['peak_mb']:8.0f}  " + "  ".join(cells))
    last = rows[-1]
    print(f"ratio = time per step at a size / time per step at {first['steps']:,} steps; "
          f"{last['steps'] // first['steps']}x the steps took "
          + ", ".join(f"{stage} {last[stage] / first[stage]:.1f}x" for stage in STAGES))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the two smallest sizes only")
    parser.add_argument("--shape", choices=SHAPES, action="append")
    parser.add_argument("--one", nargs=2, metavar=("SHAPE", "STEPS"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        print(json.dumps(measure(args.one[0], int(args.one[1]))))
        return
    sizes = SIZES[:2] if args.quick else SIZES
    print("CPU seconds of each stage, one fresh process per size (a shared machine makes "
          "them vary; compare the ratios)")
    for shape in args.shape or SHAPES:
        report([in_a_fresh_process(shape, n) for n in sizes])


if __name__ == "__main__":
    main()
