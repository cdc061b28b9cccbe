"""The report of a campaign: the tables, the figure, the configuration and the verdict, as
an HTML page and a Markdown page in one folder.

Nothing in it depends on when or where the campaign ran (no date, no host, no number of
jobs), so the same rows give byte-identical pages, which can be kept under version control
and compared.
"""

from __future__ import annotations

from collections import Counter
from functools import lru_cache
from pathlib import Path
from typing import Any, Sequence

import attrs
import jinja2

from gisdsl.report.figures import write_qoi_figure
from gisdsl.report.qoi import (VIRTUAL_BEST, RunLike, Summary, Verdict, runs_for_width,
                               summarise, verdict)
from gisdsl.report.tables import Grid, markdown_table, mean_grid, solved_grid, status_grid

FIGURE = "qoi_normalised.png"


@attrs.frozen
class SampleNote:
    """What a sampled campaign can say about the whole site, and what a tighter one costs."""

    sampled: int  # situations drawn
    population: int | None  # situations of the whole campaign
    width: float  # the wanted full width of the 95 % interval
    estimates: tuple[tuple[str, float | None, float, float], ...]  # (planner, share, low, high)
    needed_worst: int  # situations for that width whatever the share
    needed_observed: tuple[tuple[str, int], ...]  # at each planner's observed share

    @property
    def lines(self) -> list[str]:
        half = f"±{100 * self.width / 2:g} %"
        of = f" from {self.population:,}" if self.population else ""
        out = [f"{self.sampled:,} situations sampled uniformly{of}; estimated share of all "
               f"situations solved (Wilson 95 %):"]
        for planner, share, low, high in self.estimates:
            s = "–" if share is None else f"{100 * share:.1f} %"
            out.append(f"  {planner}: {s} [{100 * low:.1f} %, {100 * high:.1f} %]")
        out.append(f"For {half} you need {self.needed_worst:,} runs per planner in the worst "
                   f"case (a share of 50 %).")
        if self.needed_observed:
            at = ", ".join(f"{p} {n:,}" for p, n in self.needed_observed)
            out.append(f"At the shares observed here: {at}.")
        return out

    def as_json(self) -> dict:
        return {"sampled": self.sampled, "population": self.population, "width": self.width,
                "estimates": [{"planner": p, "share": s, "ci_low": lo, "ci_high": hi}
                              for p, s, lo, hi in self.estimates],
                "runs_needed_worst_case": self.needed_worst,
                "runs_needed_at_observed_share": dict(self.needed_observed)}


def sample_note(summary: Summary, sampled: int, population: int | None,
                width: float = 0.05) -> SampleNote:
    estimates, needed = [], []
    for p in summary.rows:
        cell = summary.cell(p, None)
        low, high = cell.interval
        estimates.append((p, cell.share, low, high))
        if cell.share is not None:
            needed.append((p, runs_for_width(width, cell.share)))
    return SampleNote(sampled, population, width, tuple(estimates), runs_for_width(width),
                      tuple(needed))


@attrs.frozen
class Unsolved:
    """A planner that solved none of its runs, and what it mostly answered instead."""

    planner: str
    runs: int
    status: str  # the most common status of its runs (error, timeout, crashed, ...)
    count: int  # runs with that status
    message: str | None = None  # the most common message of those runs, shortened

    @property
    def text(self) -> str:
        said = f': "{self.message}"' if self.message else ""
        return f"{self.planner} ({self.status} in {self.count} of {self.runs} runs{said})"

    def as_json(self) -> dict:
        return attrs.asdict(self)


def _short(message: str | None, most: int = 100) -> str | None:
    if not message:
        return None
    line = " ".join(message.split())
    return line if len(line) <= most else line[:most - 1].rstrip() + "…"


def solved_nothing(runs: Sequence[RunLike], planners: Sequence[str]) -> tuple[Unsolved, ...]:
    """The planners with stored runs and not one valid plan, in portfolio order."""
    out = []
    for p in planners:
        mine = [r for r in runs if r.planner == p]
        if not mine or any(r.status == "solved" for r in mine):
            continue
        (status, count), = Counter(r.status for r in mine).most_common(1)
        messages = Counter(m for r in mine if r.status == status
                           and (m := _short(getattr(r, "message", None))))
        message = messages.most_common(1)[0][0] if messages else None
        out.append(Unsolved(p, len(mine), status, count, message))
    return tuple(out)


@attrs.frozen
class Report:
    """Everything the terminal, `--json`, the Markdown and the HTML page show."""

    site: str
    source: str
    campaign: str
    model_hash: str
    config: dict
    total: int
    stored: int
    summary: Summary
    verdict: Verdict
    grids: tuple[Grid, ...]
    sample: SampleNote | None = None
    empty_nps: tuple[int, ...] = ()  # n_ps asked for that no situation of the site has
    unsolved: tuple[Unsolved, ...] = ()  # planners that solved none of their runs

    @property
    def unsolved_note(self) -> str:
        if not self.unsolved:
            return ""
        one = len(self.unsolved) == 1
        return (f"{'This planner' if one else 'These planners'} solved nothing: "
                + "; ".join(u.text for u in self.unsolved) + ".")

    @property
    def empty_note(self) -> str:
        if not self.empty_nps:
            return ""
        listed = ", ".join(map(str, self.empty_nps))
        return (f"No situation has n_ps = {listed}{' (sampled: none drawn)' if self.sample else ''}; "
                "the verdict is about the other n_ps.")

    @property
    def complete(self) -> bool:
        return self.stored >= self.total

    def as_json(self) -> dict:
        return {"site": self.site, "source": self.source, "campaign": self.campaign,
                "model_hash": self.model_hash, "config": self.config, "total": self.total,
                "stored": self.stored, "complete": self.complete,
                "verdict": self.verdict.as_json(), "cells": self.summary.as_json(),
                "sample": self.sample.as_json() if self.sample else None,
                "empty_nps": list(self.empty_nps),
                "solved_nothing": [u.as_json() for u in self.unsolved]}


def build_report(runs: Sequence[RunLike], planners: Sequence[str], nps: Sequence[int], *,
                 site: str, source: str, campaign: str, model_hash: str, config: dict,
                 total: int, target: float = 0.9, width: float = 0.05,
                 population: int | None = None) -> Report:
    summary = summarise(runs, planners, nps)
    grids = (solved_grid(summary), mean_grid(summary, "makespan"), mean_grid(summary, "actions"),
             status_grid(runs, tuple(planners)))
    note = None
    if config.get("sample"):
        note = sample_note(summary, len({r.situation for r in runs}), population, width)
    empty = tuple(n for n in summary.nps if not summary.cell(VIRTUAL_BEST, n).runs)
    return Report(site, source, campaign, model_hash, config, total, len(runs), summary,
                  verdict(summary, target), grids, note, empty if runs else (),
                  solved_nothing(runs, planners))


def report_for(info, runs: Sequence[RunLike], target: float = 0.9,
               width: float = 0.05) -> Report:
    """The report of a stored campaign (a `campaign.store.CampaignInfo`) from its runs."""
    config = info.config
    return build_report(runs, config["planners"], config["nps"], site=info.site,
                        source=info.source, campaign=info.id, model_hash=info.model_hash,
                        config=config, total=info.total, target=target, width=width,
                        population=info.population)


@lru_cache(maxsize=1)
def _templates() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.PackageLoader("gisdsl.report", "templates"),
        autoescape=jinja2.select_autoescape(["html", "html.j2"]),
        trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True,
        undefined=jinja2.StrictUndefined)


def _context(report: Report) -> dict[str, Any]:
    config = [(k, ", ".join(map(str, v)) if isinstance(v, (list, tuple)) else
               ("all" if v is None and k == "sample" else "–" if v is None else str(v)))
              for k, v in report.config.items()]
    return {"r": report, "config": config, "figure": FIGURE, "virtual_best": VIRTUAL_BEST,
            "markdown_table": markdown_table, "grids": report.grids}


def write_report(report: Report, folder: str | Path) -> dict[str, Path]:
    """`index.html`, `report.md` and the figure in `folder` (created if missing)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    figure = write_qoi_figure(report.summary, folder / FIGURE)
    env = _templates()
    ctx = _context(report)
    html = folder / "index.html"
    html.write_text(env.get_template("report.html.j2").render(**ctx), encoding="utf-8")
    md = folder / "report.md"
    md.write_text(env.get_template("report.md.j2").render(**ctx), encoding="utf-8")
    return {"html": html, "markdown": md, "figure": figure}
