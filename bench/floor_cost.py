"""What floor soundness costs the planners: two `bench/table1.py` results files of one site,
one campaign on the floor-sound domain and one on the domain as published (the same seed,
so the same situations), side by side.

    .venv/bin/python bench/table1.py --sample-per-nps 10 --clock cpu --gpp floor --db floor.sqlite
    .venv/bin/python bench/table1.py --sample-per-nps 10 --clock cpu --gpp published --db published.sqlite
    .venv/bin/python bench/floor_cost.py floor.sqlite published.sqlite [--markdown]

Prints, per planner: the plans VAL accepted and how many of them the floor check rejected
(`impossible`), the share solved per n_ps under each domain, and the makespan ratio floor ÷
published over the situations both solved (the median and the range: a ratio below 1 is a
shorter plan on the sound domain).
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))


def runs_of(path: str):
    from gisdsl.campaign.store import Store

    with Store(path) as store:
        (campaign,) = store.campaigns()
        return store.runs(campaign.id, plans=False)


def rows(floor, published) -> list[tuple[str, ...]]:
    planners = list(dict.fromkeys(r.planner for r in floor))
    nps = sorted({r.n_ps for r in floor})
    out = []
    for planner in planners:
        sound = {r.situation: r for r in floor if r.planner == planner}
        loose = {r.situation: r for r in published if r.planner == planner}
        cells = []
        for n in nps:
            def share(runs):
                mine = [r for r in runs.values() if r.n_ps == n]
                return f"{sum(r.status == 'solved' for r in mine)}/{len(mine)}"
            cells.append(f"{share(sound)} / {share(loose)}")
        both = [sound[s].makespan / loose[s].makespan for s in sound
                if s in loose and sound[s].status == loose[s].status == "solved"]
        ratio = (f"{statistics.median(both):.3f} [{min(both):.3f}–{max(both):.3f}] n={len(both)}"
                 if both else "–")
        impossible = [sum(r.status == "impossible" for r in runs.values()) for runs in (sound, loose)]
        accepted = [sum(bool(r.val_ok) for r in runs.values()) for runs in (sound, loose)]
        out.append((planner, f"{impossible[0]} of {accepted[0]}", f"{impossible[1]} of {accepted[1]}",
                    *cells, ratio))
    head = ("planner", "impossible (floor)", "impossible (published)",
            *(f"n_ps={n} solved floor / published" for n in nps), "makespan floor ÷ published")
    return [head, *out]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("floor")
    parser.add_argument("published")
    parser.add_argument("--markdown", action="store_true")
    args = parser.parse_args()
    table = rows(runs_of(args.floor), runs_of(args.published))
    if args.markdown:
        print("| " + " | ".join(table[0]) + " |")
        print("|" + "---|" * len(table[0]))
        for row in table[1:]:
            print("| " + " | ".join(row) + " |")
    else:
        for row in table:
            print("  ".join(row))
    return 0


if __name__ == "__main__":
    sys.exit(main())
