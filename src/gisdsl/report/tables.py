"""The tables of a campaign, in the layout of the published Table 1: planners (and the
virtual best) as rows, n_ps as columns, a last column for every n_ps together.

`grid` gives plain strings, shared by the terminal (rich), Markdown and HTML, so the three
always show the same numbers.
"""

from __future__ import annotations

from collections import Counter
from typing import Iterable

import attrs
from rich.table import Table

from gisdsl.report.qoi import VIRTUAL_BEST, Cell, RunLike, Summary

STATUSES = ("solved", "unsolvable", "timeout", "memory", "error", "crashed", "invalid",
            "unavailable")


@attrs.frozen
class Grid:
    title: str
    head: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    note: str = ""


def pct(x: float | None) -> str:
    """`93.2`; the ends of the range as `0` and `100`, which keeps Table 1 narrow."""
    if x is None:
        return "–"
    if x in (0.0, 1.0):
        return str(int(100 * x))
    return f"{100 * x:.1f}"


def solved_cell(cell: Cell) -> str:
    """`93.2 [90.1–95.6]`: percent solved and its Wilson 95 % interval."""
    if not cell.runs:
        return "–"
    low, high = cell.interval
    return f"{pct(cell.share)} [{pct(low)}–{pct(high)}]"


def _num(x: float | None, digits: int) -> str:
    return "–" if x is None else f"{x:.{digits}f}"


def _head(summary: Summary) -> tuple[str, ...]:
    return ("planner", *(f"n_ps={n}" for n in summary.nps), "all")


def solved_grid(summary: Summary) -> Grid:
    rows = tuple((p, *(solved_cell(summary.cell(p, n)) for n in (*summary.nps, None)))
                 for p in summary.rows)
    return Grid("QoI 1: % solved [Wilson 95 % interval]", _head(summary), rows,
                "virtual best: solved by at least one planner of the portfolio")


def mean_grid(summary: Summary, attr: str) -> Grid:
    raw, norm, title, digits = {
        "makespan": ("mean_makespan", "norm_makespan", "QoI 2: mean makespan (normalised)", 1),
        "actions": ("mean_actions", "norm_actions", "QoI 3: mean number of actions (normalised)", 1),
    }[attr]
    rows = []
    for p in summary.rows:
        cells = []
        for n in (*summary.nps, None):
            c = summary.cell(p, n)
            value = getattr(c, raw)
            scaled = getattr(c, norm)
            cells.append("–" if value is None else _num(value, digits) if scaled is None else
                         f"{_num(value, digits)} ({_num(scaled, 2)})")
        rows.append((p, *cells))
    return Grid(title, _head(summary), tuple(rows),
                "normalised per n_ps over every valid plan of every planner (equation 5); "
                "0 = the best plan, 1 = the worst; 0 when all plans are equal")


def status_grid(rows: Iterable[RunLike], planners: tuple[str, ...]) -> Grid:
    counts = Counter((r.planner, r.status) for r in rows)
    used = [s for s in STATUSES if any(counts[(p, s)] for p in planners)]
    used += sorted({s for _, s in counts} - set(STATUSES))
    return Grid("Runs by status", ("planner", *used),
                tuple((p, *(str(counts[(p, s)]) for s in used)) for p in planners))


def rich_table(grid: Grid) -> Table:
    table = Table(title=grid.title, caption=grid.note or None, title_justify="left")
    for k, name in enumerate(grid.head):
        table.add_column(name, justify="left" if k == 0 else "right", no_wrap=True)
    for k, row in enumerate(grid.rows):
        last_planner = k + 1 < len(grid.rows) and grid.rows[k + 1][0] == VIRTUAL_BEST
        table.add_row(*row, end_section=last_planner,
                      style="italic" if row[0] == VIRTUAL_BEST else None)
    return table


def markdown_table(grid: Grid) -> str:
    lines = ["| " + " | ".join(grid.head) + " |",
             "|" + "|".join(":---" if k == 0 else "---:" for k in range(len(grid.head))) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in grid.rows]
    return "\n".join(lines)
