"""The published study's results, kept as data with where they come from, so that gisdsl's
own measurements can be printed beside them (bench/table1.py).

Source: the paper in ../shared/reference/000_37b9cb95272617bc.txt, section 4 "Results",
Table 1 ("Percentage of solved situational IGPPs for the four different planners and the
five different values of n_ps"), lines 583-589 of that text; the numbers of situations per
n_ps from the same section (line 575-579): 250 scenes x (141 + 101 + 55 + 27 + 14) = 338
step-set pairs, 84,500 situations, each solved by the four planners under a 10 s timeout.
"""

from __future__ import annotations

from gisdsl.report.qoi import wilson

SOURCE = ("the published study, section 4 (Results), Table 1 and the counts above it "
          "(../shared/reference/000_37b9cb95272617bc.txt, lines 575-589)")
TIMEOUT = 10.0
SCENES = 250
NPS = (4, 6, 8, 10, 12)
PAIRS = {4: 141, 6: 101, 8: 55, 10: 27, 12: 14}  # step-set pairs per n_ps (Appendix A's DG)

# percent solved within 10 s, per planner and n_ps, as printed (one decimal)
TABLE_1 = {
    "popf": {4: 84.1, 6: 84.4, 8: 77.6, 10: 66.8, 12: 64.6},
    "optic": {4: 90.2, 6: 95.0, 8: 89.8, 10: 84.7, 12: 88.1},
    "tflap": {4: 97.2, 6: 94.2, 8: 79.2, 10: 44.0, 12: 6.3},
    "tfd": {4: 98.8, 6: 94.3, 8: 93.3, 10: 93.3, 12: 94.3},
}

# the gisdsl backend that stands for each published planner; TFLAP has no public source,
# NextFLAP is its successor by the same authors (not the same planner: results may differ)
BACKEND = {"popf": "popf", "optic": "optic", "tflap": "nextflap", "tfd": "tfd"}


def runs(n_ps: int) -> int:
    """The situations the study planned at one n_ps: 250 scenes x its pairs."""
    return SCENES * PAIRS[n_ps]


def solved(planner: str, n_ps: int) -> int:
    """The number of solved situations the printed percentage stands for (rounded)."""
    return round(TABLE_1[planner][n_ps] / 100 * runs(n_ps))


def interval(planner: str, n_ps: int) -> tuple[float, float]:
    """The Wilson 95 % interval of a published share, from its number of situations (the
    paper gives none; the share is rounded to 0.1 %, which is within the interval)."""
    return wilson(solved(planner, n_ps), runs(n_ps))


def overall(planner: str) -> tuple[int, int]:
    """(solved, runs) over every n_ps: the published 'all' the paper does not print."""
    return (sum(solved(planner, n) for n in NPS), sum(runs(n) for n in NPS))


__all__ = ["SOURCE", "TIMEOUT", "SCENES", "NPS", "PAIRS", "TABLE_1", "BACKEND", "runs",
           "solved", "interval", "overall"]
