"""How compile time grows with the size of a site: parse, check and emit of generated sites,
and check (with every diagnostic rendered) of files full of mistakes.

Prints, per size, the CPU seconds of each stage and the sizes read and written; then the
growth exponent of each stage, the slope of log(time) against log(size) fitted over the
sizes: check against the bytes of the .gis file it reads, emit against the bytes of PDDL it
writes (1 means linear, 2 quadratic); and the largest measured site that compiles within 1 s.
CPU time (not wall time) because the machine may be shared; best of a few runs.

    .venv/bin/python bench/compile_scale.py            # about two minutes
    .venv/bin/python bench/compile_scale.py --quick    # the smaller sizes only
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from sites import generated_site  # noqa: E402

from gisdsl.check import Site, check  # noqa: E402
from gisdsl.diagnostics import GisError, render  # noqa: E402
from gisdsl.emit.pddl import compile_domain, problem_and_facts  # noqa: E402
from gisdsl.plugins import action_kinds  # noqa: E402
from gisdsl.parse import parse_text  # noqa: E402

# (items, agents, benches): the agents and benches grow with the items, so the PDDL grows
# faster than the file (every agent may do every step); emit is judged per output byte.
SIZES = [(10, 2, 10), (100, 5, 20), (250, 12, 50), (500, 25, 100), (1000, 50, 200),
         (2000, 100, 400)]
QUICK = SIZES[:5]
MISTAKES = [1250, 2500, 5000, 10000]  # lines of a file, each with a mistake or a warning


def cpu(runs: int, fn):
    """The best CPU time of `runs` calls, and the last value."""
    best, value = float("inf"), None
    for _ in range(runs):
        start = time.process_time()
        value = fn()
        best = min(best, time.process_time() - start)
    return best, value


def exponent(sizes: list[float], times: list[float]) -> float:
    """The least-squares slope of log(time) against log(size)."""
    points = [(math.log(s), math.log(t)) for s, t in zip(sizes, times) if t > 0 and s > 0]
    mx = sum(x for x, _ in points) / len(points)
    my = sum(y for _, y in points) / len(points)
    return (sum((x - mx) * (y - my) for x, y in points)
            / sum((x - mx) ** 2 for x, _ in points))


def unknown_bench_lines(n: int) -> str:
    """`n` item lines naming the misspelt bench `palet1`: n errors, one suggestion."""
    head = ['scenario u "unknown benches"', "robot r1",
            "room hall { itemsbench pallet1 { agentposes 1 itemposes 10 } }"]
    return "\n".join(head + [f"item part{i} stored palet1" for i in range(n)]) + "\n"


def nowhere_item_lines(n: int) -> str:
    """`n` item lines without a place: n warnings (`thing-nowhere`)."""
    head = ['scenario u "item lines"', "robot r1",
            "room hall { workbench w { agentposes 2 itemposes 2 } }"]
    return "\n".join(head + [f"item part{i}" for i in range(n)]) + "\n"


def check_and_render(scenario, text: str, kinds) -> int:
    """Check a file with many diagnostics, and render every one (as `gisdsl check` does)."""
    try:
        diagnostics = check(scenario, kinds)
    except GisError as exc:
        diagnostics = exc.diagnostics
    sources = {"mistakes.gis": text}
    return sum(len(render(d, sources)) for d in diagnostics)


def sites(sizes, kinds) -> None:
    print(f"{'items':>6} {'agents':>6} {'benches':>7} {'steps':>6} {'gis kB':>7} {'parse':>7} "
          f"{'check':>7} {'emit':>7} {'total':>7} {'PDDL kB':>8} {'facts':>9}")
    rows = []
    for items, agents, benches in sizes:
        text = generated_site(items, agents, benches)
        runs = 3 if items <= 500 else 1
        t_parse, scenario = cpu(runs, lambda: parse_text(text, "generated.gis"))
        site_kinds = {**kinds, **{k.name: k for k in scenario.actions}}
        t_check, warnings = cpu(runs, lambda: check(scenario, site_kinds))
        site = Site.of(scenario, site_kinds, warnings)  # what `check.checked` returns
        t_emit, (domain, (problem, facts)) = cpu(runs, lambda: (
            compile_domain(site), problem_and_facts(site)))
        written = len(domain) + len(problem)
        total = t_parse + t_check + t_emit
        rows.append((items, len(scenario.steps), len(text), written, t_parse, t_check, t_emit, total))
        print(f"{items:6d} {agents:6d} {benches:7d} {len(scenario.steps):6d} {len(text) / 1024:7.0f} "
              f"{t_parse:7.3f} {t_check:7.3f} {t_emit:7.3f} {total:7.3f} {written / 1024:8.0f} "
              f"{facts:9,d}")
    read = [r[2] for r in rows]
    print(f"growth exponent (1 = linear): parse {exponent(read, [r[4] for r in rows]):.2f} and "
          f"check {exponent(read, [r[5] for r in rows]):.2f} per .gis byte read, "
          f"emit {exponent([r[3] for r in rows], [r[6] for r in rows]):.2f} per PDDL byte written")
    fast = [r for r in rows if r[7] <= 1.0]
    if fast:
        items, steps, size, written, *_, total = fast[-1]
        print(f"compiles within 1 s: a site of {items:,} items, {steps:,} steps "
              f"({size / 1024:.0f} kB of .gis, {written / 1e6:.1f} MB of PDDL) in {total:.2f} s")
    else:
        print("compiles within 1 s: none of the measured sizes")


def mistakes(counts, kinds) -> None:
    print(f"\n{'lines':>6} {'unknown bench':>14} {'item nowhere':>13}   (check + render, CPU s; parse apart)")
    unknown, nowhere = [], []
    for n in counts:
        for make, times in ((unknown_bench_lines, unknown), (nowhere_item_lines, nowhere)):
            text = make(n)
            scenario = parse_text(text, "mistakes.gis")
            times.append(cpu(1, lambda: check_and_render(scenario, text, kinds))[0])
        print(f"{n:6d} {unknown[-1]:14.3f} {nowhere[-1]:13.3f}")
    print(f"growth exponent per line: unknown bench {exponent(counts, unknown):.2f}, "
          f"item nowhere {exponent(counts, nowhere):.2f}")


def main() -> None:
    kinds = dict(action_kinds())
    quick = "--quick" in sys.argv
    sites(QUICK if quick else SIZES, kinds)
    mistakes(MISTAKES[:2] if quick else MISTAKES, kinds)


if __name__ == "__main__":
    main()
