"""The plan stream: every backend's plans as they improve, each with the time it was found,
read while the planner runs and kept through the kill at the deadline; first-plan mode is
the same stream stopped at its first plan. The reading is tested on files written step by
step (no process), the pipeline with fake planners."""

from __future__ import annotations

from pathlib import Path

import attrs
import pytest

from gisdsl.planners import PlanTask, Status, run_task
from gisdsl.planners import task as task_module
from gisdsl.planners.isolate import OUTPUT_KEPT, TAIL_CHARS, Finished
from gisdsl.planners.plans import parse_plan
from gisdsl.planners.stream import MAX_LINE, STDOUT, PlanFiles, PlanStream, _Lines
from planner_testkit import fake_command, read, toml_entry

FIRST = ("0.000: (grasp robot1 a item1 p1 h1 nothing) [1.000]\n"
         "1.001: (navigate robot1 a b) [10.000]\n")  # makespan 11.001
BETTER = "0.000: (navigate robot1 a b) [5.000]\n"  # makespan 5
WORSE = "0.000: (navigate robot1 a b) [50.000]\n"


def ended(returncode: int = 0, wall: float = 2.0) -> Finished:
    return Finished(argv=("planner",), returncode=returncode, stdout="", stderr="",
                    wall_time=wall, killed_at_limit=returncode < 0)


def printed(folder: Path, text: str) -> None:
    with open(folder / ".stdout", "a") as f:
        f.write(text)


def makespans(run: Finished) -> list[float]:
    return [found.makespan for found in run.plans]


def test_a_plan_is_timed_when_it_was_read_while_the_planner_ran(tmp_path):
    stream = PlanStream(STDOUT, tmp_path)
    printed(tmp_path, "; plan 1\n" + FIRST + "; searching on\n")
    stream.poll(0.5)
    printed(tmp_path, "; plan 2\n" + BETTER)
    stream.poll(1.5)
    run = stream.finish(ended(0, wall=2.0))
    assert makespans(run) == [11.001, 5.0]
    # the second: when its last line was read (1.5 s), though only the run's end (2.0 s)
    # said that it was whole (kairos prints nothing after its last plan until it exits)
    assert [found.time for found in run.plans] == [0.5, 1.5]


def test_the_last_plan_of_a_killed_planner_counts_only_when_a_line_follows_it(tmp_path):
    printed(tmp_path, FIRST + "; better plan 2\n" + BETTER)
    killed = PlanStream(STDOUT, tmp_path).finish(ended(-15))
    assert makespans(killed) == [11.001]  # the second may be cut short: it does not count
    exited = PlanStream(STDOUT, tmp_path).finish(ended(11))
    assert makespans(exited) == [11.001, 5.0]  # its own exit: the output is whole


def test_a_planner_stopped_at_a_limit_that_exits_with_a_code_of_its_own_loses_its_cut_line(
        tmp_path):
    """Seen with POPF under --clock cpu: killed at the limit mid-line, it exited 0, and the
    cut line `112.023: (navigate human1 itembench2_agentpose1 workbench2_agentpose` was read
    as a plan step (an unreadable plan, or a plan VAL rejects for a cut duration)."""
    printed(tmp_path, FIRST + "; better plan 2\n" + BETTER + "12.0: (navigate r1 p1 p")
    stopped = attrs.evolve(ended(0), killed_at_limit=True, stopped_by="cpu")
    run = PlanStream(STDOUT, tmp_path).finish(stopped)
    assert makespans(run) == [11.001] and run.unreadable is None


def test_a_line_cut_at_the_last_poll_is_read_whole_once_the_planner_has_ended(tmp_path):
    """Seen with POPF in campaigns: a poll read its buffered output up to a block cut in a
    plan line, POPF printed the rest and exited, and `finish` fed the cut half it had kept
    from that poll after the whole line (an unreadable plan, or one VAL rejects)."""
    line = FIRST.splitlines(keepends=True)[-1]
    for cut in range(1, len(line)):
        folder = tmp_path / f"cut{cut}"
        folder.mkdir()
        stream = PlanStream(STDOUT, folder, first_only=True)
        printed(folder, "; Plan found\n" + FIRST[:-len(line)] + line[:cut])
        stream.poll(0.5)
        printed(folder, line[cut:])
        run = stream.finish(ended(0))
        assert [found.plan for found in run.plans] == [parse_plan(FIRST)], line[:cut]
        assert run.unreadable is None


def test_a_reader_that_stops_between_two_lines_loses_none_of_the_next_ones(tmp_path):
    """A consumer that leaves the lines of one read (first-plan mode stops at its plan)
    finds the rest at the next read, each line once and whole."""
    lines = _Lines(tmp_path / ".stdout")
    printed(tmp_path, "one\ntwo\nthr")
    assert next(lines.read()) == "one"  # left there: "two" and "thr" are still to read
    assert list(lines.read()) == ["two"] and lines.rest() == "thr"
    printed(tmp_path, "ee\nfour\n")
    assert next(lines.read()) == "three"  # left at the line that completed a cut one
    assert list(lines.read()) == ["four"] and lines.rest() is None


def test_first_plan_mode_is_the_same_stream_stopped_at_the_first_plan(tmp_path):
    printed(tmp_path, FIRST + "; better\n" + BETTER + "; done\n")
    assert makespans(PlanStream(STDOUT, tmp_path, first_only=True).finish(ended())) == [11.001]
    assert makespans(PlanStream(STDOUT, tmp_path).finish(ended())) == [11.001, 5.0]


def test_only_the_plans_that_improve_on_the_best_so_far_are_kept(tmp_path):
    printed(tmp_path, FIRST + ";\n" + WORSE + ";\n" + BETTER)
    assert makespans(PlanStream(STDOUT, tmp_path).finish(ended())) == [11.001, 5.0]


def test_a_broken_line_spoils_its_plan_and_not_the_ones_before_it(tmp_path):
    printed(tmp_path, FIRST + "; better\n0.000: (navigate robot1 [5.000]\n" + BETTER)
    run = PlanStream(STDOUT, tmp_path).finish(ended())
    assert makespans(run) == [11.001]
    assert "cannot read this plan step" in run.unreadable


def test_a_line_longer_than_any_plan_line_is_skipped_without_being_held(tmp_path):
    stream = PlanStream(STDOUT, tmp_path)
    printed(tmp_path, "x" * (3 * MAX_LINE))
    stream.poll(0.1)
    assert len(stream._stdout.partial) <= MAX_LINE and stream._stdout.skipping
    printed(tmp_path, "x" * MAX_LINE + "\n" + FIRST)
    assert makespans(stream.finish(ended())) == [11.001]


def numbered(workdir: Path) -> list[Path]:
    return sorted(workdir.glob("plan.*"), key=lambda p: int(p.suffix[1:]))


def test_a_plan_file_is_read_once_a_later_one_exists_or_the_planner_has_ended(tmp_path):
    stream = PlanStream(PlanFiles(numbered), tmp_path)
    (tmp_path / "plan.1").write_text(FIRST)
    stream.poll(0.2)
    assert stream.found == []  # it may still be written
    (tmp_path / "plan.2").write_text(BETTER)
    stream.poll(0.4)
    assert [f.makespan for f in stream.found] == [11.001]
    assert makespans(stream.finish(ended())) == [11.001, 5.0]
    assert all(found.time is not None and found.time >= 0 for found in stream.found)


def test_the_last_plan_file_of_a_killed_planner_loses_a_line_without_its_newline(tmp_path):
    (tmp_path / "plan.1").write_text(FIRST)
    (tmp_path / "plan.2").write_text(BETTER + "6.0: (gra")
    killed = PlanStream(PlanFiles(numbered), tmp_path).finish(ended(-9))
    assert makespans(killed) == [11.001, 5.0]
    exited = PlanStream(PlanFiles(numbered), tmp_path).finish(ended(0))
    assert makespans(exited) == [11.001] and "plan.2" in exited.unreadable


# --------------------------------------------------------------------------- through run_task

@pytest.fixture
def tiny(domain_text):
    return lambda planner, **kw: PlanTask(planner, domain_text, read("gpp-tiny.pddl"), **kw)


def test_a_plan_printed_before_the_kill_at_the_deadline_counts_in_first_plan_mode_too(
        planners_toml, tiny):
    planners_toml(toml_entry("hangs", fake_command("plan-then-hang")))
    result = run_task(tiny("hangs", timeout=2))
    assert result.status is Status.SOLVED and result.val_ok is True, result.message
    assert result.message == "the plan it printed when the deadline came"
    [found] = result.plans
    assert found.valid is True and found.time is not None
    assert found.plan == result.plan and result.n_actions == 3


def test_each_improving_plan_is_judged_by_val_and_the_best_valid_one_counts(planners_toml, tiny):
    command = fake_command("better-invalid")
    planners_toml(toml_entry("improver", command, anytime_command=command))
    result = run_task(tiny("improver", anytime=True))
    assert result.status is Status.SOLVED and result.anytime
    assert [(f.n_actions, f.valid) for f in result.plans] == [(3, True), (1, False)]
    assert result.plan == result.plans[0].plan and result.makespan == pytest.approx(12.002)
    assert "VAL rejects 1 better plan found after it" in result.message
    first = run_task(tiny("improver"))
    assert len(first.plans) == 1 and first.val_ok is True


def test_a_planner_that_prints_without_end_costs_gisdsl_a_bounded_tail(planners_toml, tiny,
                                                                       tmp_path):
    from gisdsl.planners.isolate import run_isolated

    stream = PlanStream(STDOUT, tmp_path)
    run = stream.finish(run_isolated(fake_command("chatty", "12"), tmp_path, limit=120,
                                     on_poll=stream.poll))
    assert (tmp_path / ".stdout").stat().st_size > 12_000_000
    assert len(run.stdout) <= OUTPUT_KEPT + 3 and run.stdout.startswith("...")
    assert run.plans[0].plan == parse_plan(run.stdout)
    planners_toml(toml_entry("chatty", fake_command("chatty", "12"))
                  + toml_entry("one-line", fake_command("long-line", "3")))
    result = run_task(tiny("chatty", timeout=60))
    assert result.status is Status.SOLVED and len(result.stdout_tail) <= TAIL_CHARS + 3
    assert run_task(tiny("one-line", timeout=60)).status is Status.SOLVED


def test_a_run_that_asks_for_no_memory_limit_gets_the_default_and_says_so(planners_toml, tiny,
                                                                          monkeypatch):
    monkeypatch.setattr(task_module, "default_memory_mb", lambda: 200)
    planners_toml(toml_entry("hog", fake_command("memory"))
                  + toml_entry("fine", fake_command("good-plan")))
    hog = run_task(tiny("hog", timeout=30))
    assert hog.status is Status.MEMORY and hog.memory_mb == 200
    assert run_task(tiny("fine")).as_json()["memory_mb"] == 200
    assert run_task(tiny("fine", memory_mb=300)).memory_mb == 300


def test_the_default_memory_limit_is_4096_mib_or_half_the_machine():
    assert 16 <= task_module.default_memory_mb() <= 4096


def test_anytime_under_the_cpu_clock_is_an_error_result_of_run_task(tiny):
    result = run_task(tiny("kairos", anytime=True, clock="cpu"))
    assert result.status is Status.ERROR and result.returncode is None
    assert "--clock wall" in result.message and "anytime" in result.message


def test_kairos_anytime_plans_are_timed_when_kairos_found_them_not_at_its_kill():
    """Anytime, kairos writes each better plan to `plan.K` at once; its standard output,
    a file here, reached gisdsl only at the kill (10 of 12 improving plans were timed at
    the limit). On gpp-small it finds 57.012 and then 46.011, both long before 10 s."""
    fixtures = Path(__file__).parent / "fixtures"
    result = run_task(PlanTask("kairos", (fixtures / "gpp-domain.pddl").read_text(),
                               (fixtures / "gpp-small.pddl").read_text(), timeout=10,
                               anytime=True))
    assert result.solved and result.val_ok
    assert makespans(result) == sorted(makespans(result), reverse=True)
    assert len(result.plans) >= 2 and result.makespan < result.plans[0].makespan
    found = [p.time for p in result.plans]
    assert found == sorted(found) and found[-1] < 10  # the kill comes at 10 s and after


def test_kairos_plan_files_are_read_in_the_order_written(tmp_path):
    from gisdsl.planners.kairos import _plan_files

    for k in (1, 2, 10, 9):
        (tmp_path / f"plan.{k}").write_text("")
    (tmp_path / "plan.txt").write_text("")
    assert [p.name for p in _plan_files(tmp_path)] == ["plan.1", "plan.2", "plan.9", "plan.10"]
