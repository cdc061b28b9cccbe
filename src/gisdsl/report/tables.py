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

from gisdsl.planners.results import Status
from gisdsl.report.qoi import VIRTUAL_BEST, Cell, RunLike, Summary

# every way a run ends, as `planners.Status` lists them (impossible: VAL accepted the plan,
# the floor check did not)
STATUSES = tuple(s.value for s in Status)


@attrs.frozen
class Grid:
    title: str
    head: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    note: str = ""
    value: str = "value"  # what a cell holds: the third column of the long layout
    across: str = ""  # what the columns are: the second column of the long layout
    numeric: bool = True  # cells are numbers: right-justified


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


def num(x: float | None, digits: int) -> str:
    return "–" if x is None else f"{x:.{digits}f}"


def _head(summary: Summary) -> tuple[str, ...]:
    return ("planner", *(f"n_ps={n}" for n in summary.nps), "all")


def solved_grid(summary: Summary) -> Grid:
    rows = tuple((p, *(solved_cell(summary.cell(p, n)) for n in (*summary.nps, None)))
                 for p in summary.rows)
    return Grid("QoI 1: % solved [Wilson 95 % interval]", _head(summary), rows,
                "virtual best: solved by at least one of the campaign's planners, each in "
                "its own run",
                "% solved [95 %]", "n_ps")


def mean_grid(summary: Summary, attr: str) -> Grid:
    raw, norm, title, digits, heading = {
        "makespan": ("mean_makespan", "norm_makespan", "QoI 2: mean makespan (normalised)", 1,
                     "makespan (norm.)"),
        "actions": ("mean_actions", "norm_actions",
                    "QoI 3: mean number of actions, activations included (normalised)",
                    1, "actions (norm.)"),
    }[attr]
    rows = []
    for p in summary.rows:
        cells = []
        for n in (*summary.nps, None):
            c = summary.cell(p, n)
            value = getattr(c, raw)
            scaled = getattr(c, norm)
            cells.append("–" if value is None else num(value, digits) if scaled is None else
                         f"{num(value, digits)} ({num(scaled, 2)})")
        rows.append((p, *cells))
    return Grid(title, _head(summary), tuple(rows),
                "normalised per n_ps over every valid plan of every planner (equation 5); "
                "0 = the best plan, 1 = the worst; 0 when all plans are equal", heading, "n_ps")


def status_grid(rows: Iterable[RunLike], planners: tuple[str, ...],
                statuses: tuple[str, ...] = STATUSES, title: str = "Runs by status",
                across: str = "status") -> Grid:
    """Runs per planner and status, the statuses that occur in the order of `statuses`
    (others after them, sorted); a simulation passes its end reasons."""
    counts = Counter((r.planner, r.status) for r in rows)
    used = [s for s in statuses if any(counts[(p, s)] for p in planners)]
    used += sorted({s for _, s in counts} - set(statuses))
    return Grid(title, ("planner", *used),
                tuple((p, *(str(counts[(p, s)]) for s in used)) for p in planners),
                value="runs", across=across)


def time_grid(rows: Iterable[RunLike], planners: tuple[str, ...]) -> Grid:
    """Per planner: the mean wall time and the mean CPU time of its process tree per run
    (CPU / wall above 1: it runs threads in parallel; well below 1: it waited, or the
    machine was loaded)."""
    walls: dict[str, list[float]] = {p: [] for p in planners}
    cpus: dict[str, list[float]] = {p: [] for p in planners}
    for r in rows:
        if r.planner in walls:
            if getattr(r, "wall_time", None) is not None:
                walls[r.planner].append(r.wall_time)
            if getattr(r, "cpu_time", None) is not None:
                cpus[r.planner].append(r.cpu_time)
    out = []
    for p in planners:
        wall = sum(walls[p]) / len(walls[p]) if walls[p] else None
        cpu = sum(cpus[p]) / len(cpus[p]) if cpus[p] else None
        ratio = f"{cpu / wall:.2f}" if cpu is not None and wall else "–"
        out.append((p, str(len(walls[p])), num(wall, 2), num(cpu, 2), ratio))
    return Grid("Time per run (seconds)", ("planner", "runs", "mean wall", "mean CPU", "CPU / wall"),
                tuple(out), "CPU: user + system time of the planner's whole process tree; runs "
                "of an older results file have none", "seconds", "time")


def rich_table(grid: Grid) -> Table:
    """The grid as it is: a row per planner, a column per n_ps (the published layout)."""
    table = Table(title=grid.title, caption=grid.note or None, title_justify="left",
                  caption_justify="left")
    for k, name in enumerate(grid.head):
        table.add_column(name, justify="right" if k and grid.numeric else "left",
                         no_wrap=True, overflow="fold")
    for k, row in enumerate(grid.rows):
        last_planner = k + 1 < len(grid.rows) and grid.rows[k + 1][0] == VIRTUAL_BEST
        table.add_row(*row, end_section=last_planner,
                      style="italic" if row[0] == VIRTUAL_BEST else None)
    return table


def long_table(grid: Grid) -> Table:
    """The grid one cell a line (row name, column name, value), for a narrow terminal: three
    columns whatever the number of n_ps, so nothing has to be cut. The value column has the
    width of its longest value and is never shrunk; on a very narrow terminal the two name
    columns fold onto more lines instead (never an ellipsis)."""
    table = Table(title=grid.title, caption=grid.note or None, title_justify="left",
                  caption_justify="left")
    values = [v for row in grid.rows for v in row[1:]]
    table.add_column(grid.head[0], overflow="fold")
    table.add_column(grid.across, overflow="fold")
    table.add_column(grid.value, justify="right" if grid.numeric else "left", overflow="fold",
                     width=max(map(len, [grid.value, *values])))
    prefix = f"{grid.across}=" if grid.across else None
    for k, row in enumerate(grid.rows):
        style = "italic" if row[0] == VIRTUAL_BEST else None
        for j, (name, value) in enumerate(zip(grid.head[1:], row[1:])):
            if prefix and name.startswith(prefix):  # n_ps=4 under the heading n_ps: 4
                name = name[len(prefix):]
            table.add_row(row[0] if j == 0 else "", name, value, style=style,
                          end_section=j == len(row) - 2 and k + 1 < len(grid.rows))
    return table


def natural_width(table: Table) -> int:
    """The width a table takes when nothing limits it."""
    from rich.console import Console

    probe = Console(width=100_000, file=_Null(), markup=False, emoji=False)  # as it prints
    return probe.measure(table).maximum


def fitted_table(grid: Grid, width: int | None) -> Table:
    """The published layout when it fits in `width` columns (None: no limit), else the long
    layout: no cell is ever cut (a cut Wilson interval hides the main result)."""
    wide = rich_table(grid)
    if width is None or natural_width(wide) <= width:
        return wide
    return long_table(grid)


class _Null:
    def write(self, text: str) -> int:
        return len(text)

    def flush(self) -> None:
        pass


def markdown_table(grid: Grid) -> str:
    """The grid as a Markdown table (a `|` inside a cell escaped)."""
    align = "---:" if grid.numeric else ":---"
    lines = ["| " + " | ".join(grid.head) + " |",
             "|" + "|".join(":---" if k == 0 else align for k in range(len(grid.head))) + "|"]
    lines += ["| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |"
              for row in grid.rows]
    return "\n".join(lines)
