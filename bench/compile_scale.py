"""How compile time grows with the size of a site: parse + check + emit of generated sites up
to 1,000 items, 50 agents and 200 benches. Prints the time per size, the size of the output,
and the growth ratios (time ratio / size ratio: about 1 means linear).

    .venv/bin/python bench/compile_scale.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from sites import generated_site  # noqa: E402

from gisdsl.check import check  # noqa: E402
from gisdsl.emit.pddl import compile_domain, compile_problem  # noqa: E402
from gisdsl.hooks import action_kinds  # noqa: E402
from gisdsl.parse import parse_text  # noqa: E402

SIZES = [(10, 2, 10), (100, 5, 20), (250, 12, 50), (500, 25, 100), (1000, 50, 200)]


def best_of(runs: int, fn):
    best = float("inf")
    for _ in range(runs):
        start = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - start)
    return best, value


def main() -> None:
    kinds = dict(action_kinds())
    print(f"{'items':>6} {'agents':>6} {'benches':>7} {'steps':>6} {'parse':>8} {'check':>8} "
          f"{'emit':>8} {'total':>8} {'PDDL kB':>8} {'time/size':>9}")
    previous = None
    for items, agents, benches in SIZES:
        text = generated_site(items, agents, benches)
        t_parse, scenario = best_of(3, lambda: parse_text(text, "generated.gis"))
        site_kinds = {**kinds, **{k.name: k for k in scenario.actions}}
        t_check, _ = best_of(3, lambda: check(scenario, site_kinds))
        t_emit, out = best_of(3, lambda: (compile_domain(scenario, site_kinds),
                                          compile_problem(scenario, site_kinds)))
        total = t_parse + t_check + t_emit
        size = len(out[0]) + len(out[1])
        growth = ""
        if previous:
            growth = f"{(total / previous[0]) / (size / previous[1]):9.2f}"
        print(f"{items:6d} {agents:6d} {benches:7d} {len(scenario.steps):6d} {t_parse:8.3f} "
              f"{t_check:8.3f} {t_emit:8.3f} {total:8.3f} {size / 1024:8.0f} {growth:>9}")
        previous = (total, size)
    print(f"largest site: {total:.3f} s (target: 1 s or less)")


if __name__ == "__main__":
    main()
