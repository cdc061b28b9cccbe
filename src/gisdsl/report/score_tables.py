"""The tables of the IPC scores, the paired comparison and the errors, as `Grid`s, shared by
the terminal, Markdown and HTML like the published tables."""

from __future__ import annotations

from gisdsl.report.comparison import ErrorGroup, Pair
from gisdsl.report.scores import Scores
from gisdsl.report.tables import Grid, num

COVERAGE_TITLE = "Coverage: runs solved"
QUALITY_TITLE = "IPC quality score: sum of C*/C"
AGILE_TITLE = "IPC agile time score: sum of 1 − log(t)/log(T)"
PAIRED_TITLE = "Paired: the situations both planners solved"
ERRORS_TITLE = "Errors: runs that ended in error or crashed, by message"


def _head(scores: Scores) -> tuple[str, ...]:
    return ("planner", *(f"n_ps={n}" for n in scores.nps), "all")


def score_grids(scores: Scores) -> tuple[Grid, ...]:
    """Coverage, quality and agile score per planner and n_ps, and the virtual portfolio."""
    def rows(cell_text):
        return tuple((p, *(cell_text(scores.cell(p, n)) for n in (*scores.nps, None)))
                     for p in scores.rows)

    limit = f"{scores.timeout:g} s"
    return (
        Grid(COVERAGE_TITLE, _head(scores),
             rows(lambda c: f"{c.coverage}/{c.runs}" if c.runs else "–"),
             "solved: VAL and the floor check accepted the plan; virtual best: solved by "
             "at least one of the campaign's planners, each in its own run", "solved/runs",
             "n_ps"),
        Grid(QUALITY_TITLE, _head(scores), rows(lambda c: num(c.quality, 2) if c.runs else "–"),
             "C: a solved run's makespan; C*: the best valid makespan known for its "
             "situation, from any planner in any campaign of the results file on the same "
             "problems; 0 for an unsolved run; at most one per run", "score", "n_ps"),
        Grid(AGILE_TITLE, _head(scores), rows(lambda c: num(c.agile, 2) if c.runs else "–"),
             f"IPC 2018 agile track: 1 for a run solved within 1 s, 0 unsolved, else "
             f"1 − log(t)/log(T), t the time its first valid plan was found, T = {limit} "
             "(the timeout); at most one per run", "score", "n_ps"),
    )


def paired_grid(pairs: tuple[Pair, ...]) -> Grid:
    rows = tuple((f"{p.a} vs {p.b}", str(p.both), num(p.makespan_a, 1), num(p.makespan_b, 1),
                  num(p.ratio, 3), num(p.actions_a, 1), num(p.actions_b, 1), num(p.time_a, 2),
                  num(p.time_b, 2)) for p in pairs)
    return Grid(PAIRED_TITLE, ("a vs b", "both solved", "makespan a", "makespan b",
                               "a ÷ b (median)", "actions a", "actions b", "time a (s)",
                               "time b (s)"), rows,
                "means over the situations both solved (QoI 2 and 3 above average each "
                "planner's own plans); a ÷ b: the median ratio of their makespans, situation "
                "by situation; time: to the first valid plan", "value", "measure")


def errors_grid(groups: tuple[ErrorGroup, ...]) -> Grid:
    rows = tuple((g.status, str(g.runs), ", ".join(f"{p} {n}" for p, n in g.planners),
                  g.message) for g in groups)
    note = ("grouped by status and message, the largest group first (Downward Lab's "
            "unexplained errors)" if groups else "no run ended in error or crashed")
    return Grid(ERRORS_TITLE, ("status", "runs", "planners", "message"), rows, note, "value",
                "column", numeric=False)


__all__ = ["score_grids", "paired_grid", "errors_grid", "COVERAGE_TITLE", "QUALITY_TITLE",
           "AGILE_TITLE", "PAIRED_TITLE", "ERRORS_TITLE"]
