"""The report folder: tables, figure and pages, the same bytes for the same rows."""

from __future__ import annotations

from gisdsl.report.page import build_report, write_report
from gisdsl.report.tables import rich_table, solved_grid

from test_qoi import ROWS

CONFIG = {"planners": ["p", "q"], "nps": [4, 6], "scenes": 2, "seed": 1, "timeout": 10.0,
          "sample": None, "memory_mb": None}


def report(**kw):
    return build_report(ROWS, ["p", "q"], [4, 6], site="tiny", source="tiny.gis",
                        campaign="0123456789abcdef", model_hash="f" * 64, config=CONFIG,
                        total=8, **kw)


def test_the_same_rows_give_byte_identical_pages_and_figure(tmp_path):
    a = write_report(report(), tmp_path / "a")
    b = write_report(report(), tmp_path / "b")
    assert set(a) == {"html", "markdown", "figure", "coverage", "anytime", "paired"}
    for kind in a:
        assert a[kind].read_bytes() == b[kind].read_bytes(), kind


def test_the_figure_carries_no_software_version(tmp_path):
    png = write_report(report(), tmp_path)["figure"].read_bytes()
    assert png.startswith(b"\x89PNG") and b"matplotlib" not in png.lower()


def test_the_page_shows_table_1_the_verdict_the_figure_and_the_configuration(tmp_path):
    md = write_report(report(target=0.9), tmp_path)["markdown"].read_text()
    assert "| planner | n_ps=4 | n_ps=6 | all |" in md
    assert "| p | 100 [" in md and "| virtual best |" in md
    assert "the 90.0 % target is NOT SHOWN" in md
    assert "](qoi_normalised.png)" in md and "| timeout | 10.0 |" in md
    html = (tmp_path / "index.html").read_text()
    assert '<tr class="best"><td>virtual best</td>' in html and "NOT SHOWN" in html


def test_a_sampled_campaign_says_how_many_runs_a_narrower_interval_needs(tmp_path):
    r = build_report(ROWS, ["p", "q"], [4, 6], site="tiny", source="tiny.gis", campaign="c",
                     model_hash="0" * 64, config={**CONFIG, "sample": 4}, total=8,
                     population=100, width=0.05)
    text = "\n".join(r.sample.lines)
    assert "4 situations sampled uniformly from 100" in text
    assert "For ±2.5 % you need 1,5" in text
    assert r.as_json()["sample"]["runs_needed_worst_case"] > 1500


def test_the_terminal_table_has_a_row_per_planner_and_the_virtual_best():
    table = rich_table(solved_grid(report().summary))
    assert table.row_count == 3 and [c.header for c in table.columns][-1] == "all"


def test_an_n_ps_without_situations_is_named_and_left_out_of_the_verdict(tmp_path):
    r = build_report(ROWS, ["p", "q"], [4, 6, 8], site="tiny", source="tiny.gis", campaign="c",
                     model_hash="0" * 64, config=CONFIG, total=8, target=0.5)
    assert r.empty_nps == (8,) and r.verdict.outcome == "not shown"
    assert {u.n_ps for u in r.verdict.chosen.undecided} <= {4, 6}
    assert "The site has no situation with n_ps = 8" in write_report(r, tmp_path)["markdown"].read_text()


def test_an_n_ps_a_sample_drew_nothing_of_says_how_many_situations_it_has():
    r = build_report(ROWS, ["p", "q"], [4, 6, 8, 10], site="tiny", source="tiny.gis",
                     campaign="c", model_hash="0" * 64, config={**CONFIG, "sample": 4}, total=8,
                     population=600, population_by_nps={4: 100, 6: 250, 8: 0, 10: 250})
    assert r.empty_note == ("The site has no situation with n_ps = 8; 250 situations have "
                            "n_ps = 10; the sample of 4 drew none of them; the verdict is "
                            "about the other n_ps.")
    old_file = build_report(ROWS, ["p", "q"], [4, 6, 10], site="tiny", source="tiny.gis",
                            campaign="c", model_hash="0" * 64, config={**CONFIG, "sample": 4},
                            total=8, population=600)
    assert "the sample of 4 drew no situation with n_ps = 10" in old_file.empty_note.lower()


def test_a_table_of_one_planner_prints_on_the_terminal():
    from rich.console import Console

    from gisdsl.report.tables import status_grid

    r = build_report(ROWS[:1], ["p"], [4], site="t", source="t.gis", campaign="c",
                     model_hash="0" * 64, config=CONFIG, total=1)
    console = Console(file=__import__("io").StringIO(), width=120)
    for grid in r.grids + (status_grid(ROWS[:1], ("p",)),):
        console.print(rich_table(grid))
    assert "virtual best" in console.file.getvalue()


# ---- narrow terminals and planners that solved nothing ------------------------------------

import html  # noqa: E402

import attrs  # noqa: E402

from gisdsl.report.tables import fitted_table, natural_width  # noqa: E402
from test_qoi import R  # noqa: E402


@attrs.frozen
class M(R):
    message: str | None = None


NPS = (4, 6, 8, 10, 12)
# kairos solves everything; lpg gives up every time; aries times out every time.
WIDE_ROWS = [row for n in NPS for s in range(3) for row in (
    M(f"{n}-{s}", "kairos", n, "solved", 10.0 + s, 4 + s),
    M(f"{n}-{s}", "lpg", n, "error", message="LPG gave up after its restarts"),
    M(f"{n}-{s}", "aries", n, "timeout"))]


def wide_report(**kw):
    return build_report(WIDE_ROWS, ["kairos", "lpg", "aries"], NPS, site="grippers",
                        source="g.gis", campaign="0123456789abcdef", model_hash="0" * 64,
                        config={**CONFIG, "planners": ["kairos", "lpg", "aries"],
                                "nps": list(NPS)}, total=len(WIDE_ROWS), **kw)


def printed(table, width: int) -> str:
    from io import StringIO

    from rich.console import Console

    console = Console(file=StringIO(), width=width, color_system=None)
    console.print(table)
    return console.file.getvalue()


def test_table_1_too_wide_for_80_columns_is_shown_one_cell_a_line_with_every_interval_whole():
    grid = solved_grid(wide_report().summary)
    text = printed(fitted_table(grid, 80), 80)
    assert "…" not in text and max(map(len, text.splitlines())) <= 80
    for row in grid.rows:  # every interval of every planner, whole
        for cell in row[1:]:
            assert cell in text
    assert "100 [79.6–100]" in text and "0 [0–20.4]" in text and "% solved [95 %]" in text


def test_table_1_keeps_the_published_layout_when_it_fits():
    grid = solved_grid(wide_report().summary)
    table = fitted_table(grid, 200)
    assert [c.header for c in table.columns] == ["planner", *(f"n_ps={n}" for n in NPS), "all"]
    assert natural_width(table) <= 200 and "…" not in printed(table, 200)


def test_a_long_table_folds_a_value_rather_than_cut_it_on_a_very_narrow_terminal():
    grid = solved_grid(wide_report().summary)
    text = printed(fitted_table(grid, 30), 30)
    assert "…" not in text and "virtual" in text


def test_a_planner_that_solved_nothing_is_named_with_its_dominant_status_in_both_pages(tmp_path):
    r = wide_report()
    assert [(u.planner, u.status, u.count, u.runs) for u in r.unsolved] == [
        ("lpg", "error", 15, 15), ("aries", "timeout", 15, 15)]
    paths = write_report(r, tmp_path)
    for kind in ("markdown", "html"):
        text = paths[kind].read_text()
        assert "These planners solved nothing: lpg (error in 15 of 15 runs" in text, kind
        assert '"LPG gave up after its restarts"' in text or \
            "&#34;LPG gave up after its restarts&#34;" in text, kind
        assert "aries (timeout in 15 of 15 runs)" in text, kind
    assert r.as_json()["solved_nothing"][0]["status"] == "error"


def test_a_report_where_every_planner_solved_something_says_nothing_of_the_kind(tmp_path):
    r = report()
    assert r.unsolved == () and r.unsolved_note == ""
    assert "solved nothing" not in write_report(r, tmp_path)["markdown"].read_text()


def test_a_planner_without_a_valid_plan_is_marked_in_the_legend_of_the_figure():
    from gisdsl.report.figures import qoi_figure

    fig = qoi_figure(wide_report().summary)
    (legend,) = fig.legends  # below the panels, over no point
    labels = [t.get_text() for t in legend.get_texts()]
    assert labels == ["kairos", "lpg (no valid plan)", "aries (no valid plan)"]


def test_every_table_of_a_report_prints_within_80_columns_without_cutting_a_cell():
    from gisdsl.report.tables import status_grid

    r = wide_report()
    for grid in r.grids + (status_grid(WIDE_ROWS, ("kairos", "lpg", "aries")),):
        text = printed(fitted_table(grid, 80), 80)
        assert max(map(len, text.splitlines())) <= 80 and "…" not in text, grid.title
        assert all(cell in text for row in grid.rows for cell in row[1:]), grid.title


# ---- runs near the time limit --------------------------------------------------------------

@attrs.frozen
class Timed:
    situation: str
    planner: str
    n_ps: int
    status: str
    wall_time: float | None
    cpu_time: float | None = None
    makespan: float | None = None
    n_actions: int | None = None


TIMED = [Timed("a", "p", 4, "solved", 9.45, 9.3, 10.0, 5),   # solved, but only just
         Timed("b", "p", 4, "timeout", 11.5, 6.1),              # starved by the load
         Timed("c", "q", 4, "timeout", 10.2, 10.1),             # used its whole limit
         Timed("d", "q", 4, "solved", 2.0, 1.9, 12.0, 6),       # far from the limit
         Timed("e", "q", 4, "solved", 8.99, 8.9, 12.0, 6)]      # just under 90 %


def timed_report(clock="wall"):
    return build_report(TIMED, ["p", "q"], [4], site="t", source="t.gis", campaign="c",
                        model_hash="0" * 64, config={**CONFIG, "clock": clock}, total=5)


def test_runs_that_ended_within_ten_percent_of_the_limit_are_counted_as_load_dependent(tmp_path):
    note = timed_report().limit
    assert (note.count, note.solved, note.timeouts, note.starved) == (3, 1, 2, 1)
    assert dict(note.near) == {"p": 2, "q": 1}
    assert note.text.startswith("3 of 5 runs ended within 10 % of the 10 s wall-clock limit")
    assert "depends on the machine's load" in note.text and "--clock cpu" in note.text
    paths = write_report(timed_report(), tmp_path)
    for kind in ("html", "markdown"):
        assert "depends on the machine's load" in html.unescape(paths[kind].read_text())
    assert timed_report().as_json()["limit"]["near_limit"] == 3


def test_under_the_cpu_clock_the_cpu_time_decides_what_is_near_the_limit():
    note = timed_report("cpu").limit
    assert note.count == 2  # 9.3 and 10.1 s of CPU time
    assert "CPU-time limit" in note.text and "not on the machine's load" in note.text
    # the timeout with 6.1 s of CPU time was ended by the backstop: load-dependent after all
    assert note.starved == 1 and "ended by the wall-clock backstop" in note.text


def test_a_stratified_campaign_says_what_each_n_ps_drew_and_what_its_columns_estimate(tmp_path):
    r = build_report(ROWS, ["p", "q"], [4, 6, 14], site="tiny", source="tiny.gis", campaign="c",
                     model_hash="0" * 64, config={**CONFIG, "nps": [4, 6, 14], "sample_per_nps": 2},
                     total=8, population=50, population_by_nps={4: 40, 6: 10, 14: 0})
    text = "\n".join(r.sample.lines)
    assert "situations sampled from 50, 2 at each n_ps, uniformly within it (stratified)" in text
    assert "n_ps = 4: 2 of 40\n  n_ps = 6: 2 of 10\n  n_ps = 14: 0 of 0 (the site has none)" in text
    assert "does not estimate the share of all situations" in text
    assert r.plan == "a stratified sample, 2 situations at each n_ps (n_ps = 14 has none)"
    data = r.as_json()["sample"]
    assert data["per_nps"] == 2 and data["fewer_than_asked"] == [14]
    md = write_report(r, tmp_path)["markdown"].read_text()
    assert "| sample | 2 per n_ps |" in md and "- planned: a stratified sample" in md
    plain = write_report(report(), tmp_path / "plain")["markdown"].read_text()
    assert "planned:" not in plain and "| sample | all |" in plain


def test_a_report_from_a_results_file_is_the_same_bytes_each_time_it_is_written(tmp_path):
    from gisdsl.campaign.store import Store
    from gisdsl.report.page import report_for

    from test_browser import stored_rows

    info, runs, db = stored_rows(tmp_path / "r.sqlite")
    written = []
    for name in ("a", "b"):
        with Store(db, readonly=True) as store:
            written.append(write_report(report_for(info, runs, store=store), tmp_path / name))
    a, b = written
    assert set(a) == {"html", "markdown", "figure", "coverage", "anytime", "paired"}
    for kind in a:
        assert a[kind].read_bytes() == b[kind].read_bytes(), kind


def test_the_virtual_best_is_told_as_the_campaigns_planners_not_as_the_portfolio_planner(tmp_path):
    """`portfolio` is a planner's name now: the virtual best, the best of each planner's
    own run, must not be called by it."""
    md = write_report(report(target=0.9), tmp_path)["markdown"].read_text()
    assert "virtual best: solved by at least one of the campaign's planners" in md
    assert "of the portfolio" not in md and "in parallel" not in md
