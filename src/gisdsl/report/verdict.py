"""Whether a site meets the target share of solved problems, said no more strongly than the
runs show it: MEETS, FAILS or NOT SHOWN.

A share observed over n runs is known only up to its Wilson 95 % interval. A cell (one
planner at one n_ps) MEETS the target when the interval's lower end reaches it, FAILS when
its upper end is below it, and is NOT SHOWN either way otherwise. A planner MEETS when every
n_ps it ran MEETS, FAILS when one n_ps FAILS, and is NOT SHOWN otherwise; the site MEETS
when one planner does (that planner can be deployed alone), FAILS when every planner does,
and is NOT SHOWN otherwise. The portfolio (virtual best) is judged the same way, as advice.

For an undecided cell the verdict says how many runs would decide it: the smallest n whose
Wilson interval, at the share observed so far, lies wholly on one side of the target
(`runs_to_decide`). A share equal to the target is never decided by more runs at that share.
"""

from __future__ import annotations

import attrs

from gisdsl.report.qoi import VIRTUAL_BEST, Cell, Summary, wilson

MEETS = "meets"
FAILS = "fails"
NOT_SHOWN = "not shown"
MOST_RUNS = 10_000_000  # beyond this many runs a cell counts as undecidable


def cell_outcome(cell: Cell, target: float) -> str:
    low, high = cell.interval
    if low >= target:
        return MEETS
    if high < target:
        return FAILS
    return NOT_SHOWN


def _decided(share: float, n: int, target: float) -> bool:
    low, high = wilson(share * n, n)
    return low >= target if share > target else high < target


def runs_to_decide(share: float, target: float, most: int = MOST_RUNS) -> int | None:
    """The fewest runs n whose Wilson 95 % interval around `share` (share x n successes)
    lies wholly above the target (share > target) or wholly below it (share < target);
    None when the share is the target or more than `most` runs would be needed. The ends of
    the interval move towards the share as n grows, so the first such n is found by
    doubling and then bisecting."""
    if share == target:
        return None
    hi = 1
    while not _decided(share, hi, target):
        if hi > most:
            return None
        hi *= 2
    lo = max(1, hi // 2)
    while lo < hi:
        mid = (lo + hi) // 2
        if _decided(share, mid, target):
            hi = mid
        else:
            lo = mid + 1
    return lo


@attrs.frozen
class Undecided:
    """An n_ps whose interval straddles the target, and the runs that would decide it."""

    n_ps: int | None
    runs: int  # runs stored now
    share: float
    target: float
    needed: int | None  # runs at the observed share that decide it (None: none do)

    @property
    def way(self) -> str:
        """What those runs would show: that it meets the target, or that it fails it."""
        return MEETS if self.share > self.target else FAILS

    def text(self) -> str:
        if self.needed is None:
            return (f"no number of runs at the observed share decides n_ps = {self.n_ps} "
                    f"({_pct(self.share)}, {self.runs} runs)")
        would = "meets" if self.way == MEETS else "fails"
        return (f"{self.needed:,} runs at n_ps = {self.n_ps} (now {self.runs:,}) would show "
                f"that it {would} the target")

    def as_json(self) -> dict:
        return {"n_ps": self.n_ps, "runs": self.runs, "share": self.share,
                "runs_needed": self.needed, "would_show": self.way}


def deciding_text(undecided: tuple[Undecided, ...]) -> str:
    """The runs that decide, n_ps that need the same number said once: `35 runs at n_ps =
    4, 6 (now 2 and 3) would show that it meets the target`."""
    groups: dict[tuple[int | None, str], list[Undecided]] = {}
    for u in undecided:
        groups.setdefault((u.needed, u.way), []).append(u)
    said = []
    for (needed, way), cells in groups.items():
        if needed is None or len(cells) == 1:
            said += [u.text() for u in cells]
            continue
        nps = ", ".join(str(u.n_ps) for u in cells)
        now = ", ".join(f"{u.runs:,}" for u in cells)
        said.append(f"{needed:,} runs at each of n_ps = {nps} (now {now}) would show that it "
                    f"{'meets' if way == MEETS else 'fails'} the target")
    return "; ".join(said)


@attrs.frozen
class Judged:
    """One planner (or the virtual best) judged against the target."""

    planner: str
    outcome: str
    worst: Cell  # its weakest cell: the lowest lower end of an interval
    undecided: tuple[Undecided, ...] = ()

    @property
    def deciding(self) -> tuple[Undecided, ...]:
        """The undecided n_ps that decide the planner at the shares observed: the first one
        that would fail decides it alone; otherwise every one must meet."""
        failing = [u for u in self.undecided if u.way == FAILS and u.needed is not None]
        if failing:
            return (min(failing, key=lambda u: u.needed),)
        return self.undecided


def judge(summary: Summary, planner: str, target: float) -> Judged | None:
    """The planner's outcome over the n_ps it has runs at; None without a run."""
    cells = [summary.cell(planner, n) for n in summary.nps if summary.cell(planner, n).runs]
    if not cells:
        return None
    outcomes = [cell_outcome(c, target) for c in cells]
    outcome = (MEETS if all(o == MEETS for o in outcomes) else
               FAILS if FAILS in outcomes else NOT_SHOWN)
    worst = min(cells, key=lambda c: (c.interval[0], c.share, -c.n_ps))
    if outcome == FAILS:
        worst = min((c for c, o in zip(cells, outcomes) if o == FAILS),
                    key=lambda c: (c.interval[1], -c.n_ps))
    undecided = tuple(Undecided(c.n_ps, c.runs, c.share, target,
                                runs_to_decide(c.share, target))
                      for c, o in zip(cells, outcomes) if o == NOT_SHOWN)
    return Judged(planner, outcome, worst, undecided if outcome == NOT_SHOWN else ())


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.1f} %"


def _interval(cell: Cell) -> str:
    low, high = cell.interval
    return (f"{_pct(cell.share)} at n_ps = {cell.n_ps} over {cell.runs:,} runs, 95 % interval "
            f"{100 * low:.1f}–{100 * high:.1f} %")


@attrs.frozen
class Verdict:
    """The site against the target: `outcome` is MEETS, FAILS or NOT SHOWN (`meets` is
    True for MEETS alone, what `validate --check` asks); `planner` the one that meets it,
    or the one nearest to it; `portfolio` the virtual best judged the same way."""

    target: float
    outcome: str
    chosen: Judged | None
    portfolio: Judged | None

    @property
    def meets(self) -> bool:
        return self.outcome == MEETS

    @property
    def planner(self) -> str | None:
        return self.chosen.planner if self.chosen else None

    @property
    def worst(self) -> Cell | None:
        return self.chosen.worst if self.chosen else None

    @property
    def portfolio_meets(self) -> bool:
        return self.portfolio is not None and self.portfolio.outcome == MEETS

    @property
    def text(self) -> str:
        pct = _pct(self.target)
        chosen = self.chosen
        if chosen is None:
            return f"No run was stored: nothing to say about the {pct} target yet."
        where = _interval(chosen.worst)
        if self.outcome == MEETS:
            return (f"The site MEETS the {pct} target: {chosen.planner} solves at least {pct} "
                    f"of the problems at every n_ps with 95 % confidence (weakest: {where}).")
        if self.outcome == FAILS:
            text = (f"The site FAILS the {pct} target: even the best planner, {chosen.planner}, "
                    f"solves only {where}, wholly below the target.")
        else:
            text = (f"Whether the site meets the {pct} target is NOT SHOWN: the nearest planner, "
                    f"{chosen.planner}, solves {where}, which reaches both sides of the target. "
                    f"At the shares observed, {deciding_text(chosen.deciding)}.")
        return text + self._advice()

    def _advice(self) -> str:
        p = self.portfolio
        if p is None:
            return ""
        said = {MEETS: "would meet it", FAILS: "would fail it too",
                NOT_SHOWN: "is not shown to meet or fail it either"}[p.outcome]
        return (f" The best of every planner's own run (the virtual best) {said} (weakest: "
                f"{_interval(p.worst)}).")

    def as_json(self) -> dict:
        chosen = self.chosen
        return {"target": self.target, "outcome": self.outcome, "meets": self.meets,
                "planner": self.planner,
                "undecided": [u.as_json() for u in chosen.undecided] if chosen else [],
                "portfolio_outcome": self.portfolio.outcome if self.portfolio else None,
                "portfolio_meets": self.portfolio_meets, "text": self.text}


def verdict(summary: Summary, target: float = 0.9) -> Verdict:
    judged = [j for p in summary.planners if (j := judge(summary, p, target)) is not None]
    # the virtual best of one planner is that planner: no advice to give
    portfolio = judge(summary, VIRTUAL_BEST, target) if len(summary.planners) > 1 else None
    if not judged:
        return Verdict(target, NOT_SHOWN, None, portfolio)
    order = {p: k for k, p in enumerate(summary.planners)}
    meeting = [j for j in judged if j.outcome == MEETS]
    if meeting:  # the surest of them: the highest lower end at its weakest n_ps
        best = max(meeting, key=lambda j: (j.worst.interval[0], -order[j.planner]))
        return Verdict(target, MEETS, best, portfolio)
    open_ = [j for j in judged if j.outcome == NOT_SHOWN]
    if open_:  # the nearest: the highest observed share at its weakest n_ps
        best = max(open_, key=lambda j: (min(u.share for u in j.undecided),
                                         j.worst.interval[0], -order[j.planner]))
        return Verdict(target, NOT_SHOWN, best, portfolio)
    best = max(judged, key=lambda j: (j.worst.interval[1], -order[j.planner]))
    return Verdict(target, FAILS, best, portfolio)


__all__ = ["MEETS", "FAILS", "NOT_SHOWN", "Verdict", "Judged", "Undecided", "verdict",
           "judge", "cell_outcome", "runs_to_decide"]
