"""The TFD driver's orchestration of its three stages under one deadline, with stand-in
stages (small scripts that write what TFD's stages write), and the tfd and nextflap
backends' reading of finished runs. The real planners are in test_tfd_nextflap.py."""

from __future__ import annotations

import os
import stat
import sys
import time
from pathlib import Path

import pytest

from gisdsl.planners import Status
from gisdsl.planners import tfd_driver
from gisdsl.planners.isolate import Finished, run_isolated
from gisdsl.planners.nextflap import NextflapBackend
from gisdsl.planners.tfd import TfdBackend, best_plan

PLAN = "0.001: (navigate robot1 a b) [10.0]\n10.002: (grasp robot1 b thing1) [1.0]\n"


def stage(folder: Path, name: str, body: str) -> Path:
    """A stand-in stage: a Python script (executable) with `body` after `import ...`."""
    path = folder / name
    path.write_text(f"#!{sys.executable}\nimport os, pathlib, sys, time\n{body}\n")
    path.chmod(path.stat().st_mode | stat.S_IEXEC)
    return path


def stages(folder: Path, translate="pathlib.Path('output.sas').write_text('sas')",
           preprocess="sys.stdin.read(); pathlib.Path('output').write_text('pre')",
           search="pathlib.Path('plan').write_text(PLAN)") -> list[str]:
    folder.mkdir(exist_ok=True)
    head = f"PLAN = {PLAN!r}\nARGS = sys.argv[1:]\n"
    return ["--translate", str(stage(folder, "translate.py", head + translate)),
            "--preprocess", str(stage(folder, "preprocess", head + preprocess)),
            "--search", str(stage(folder, "search", head + search))]


def drive(tmp_path: Path, argv: list[str], deadline: float = 30) -> Finished:
    """The driver as the backend runs it: its own process, in the run's folder."""
    work = tmp_path / "run"
    work.mkdir(exist_ok=True)
    (tmp_path / "d.pddl").write_text("(define (domain d))")
    (tmp_path / "p.pddl").write_text("(define (problem p))")
    return run_isolated([sys.executable, tfd_driver.__file__, *argv, "--deadline", f"{deadline:g}",
                         str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")], work, deadline + 30)


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")


# --------------------------------------------------------------------------- the search command

def test_the_study_settings_are_separate_arguments_and_the_first_plan_ends_the_search():
    argv = tfd_driver.search_argv("search", tfd_driver.STUDY_OPTIONS, anytime=False)
    assert argv == ["search", "y", "Y", "e", "r", "O", "1", "C", "1", "b", "p", "plan"]


def test_anytime_is_tfds_a_option_and_nothing_else_changes():
    first = tfd_driver.search_argv("search", tfd_driver.STUDY_OPTIONS, anytime=False)
    anytime = tfd_driver.search_argv("search", tfd_driver.STUDY_OPTIONS, anytime=True)
    assert [a for a in anytime if a not in first] == ["a"]
    assert anytime[-2:] == ["p", "plan"]


def test_plan_files_are_read_in_the_order_tfd_wrote_them(tmp_path):
    for name in ("plan.10", "plan.2", "plan.1", "plan.1.orig", "plan.txt", "output"):
        (tmp_path / name).write_text(PLAN)
    assert [p.name for p in tfd_driver.plan_files(tmp_path)] == ["plan.1", "plan.2", "plan.10"]
    (tmp_path / "plan").write_text(PLAN)
    assert tfd_driver.plan_files(tmp_path)[0].name == "plan"


def test_the_best_plan_is_the_last_file_and_one_cut_short_is_passed_over(tmp_path):
    (tmp_path / "plan.1").write_text(PLAN)
    (tmp_path / "plan.2").write_text("0.001: (navigate robot1 a b) [9.0]\n")
    assert best_plan(tmp_path).makespan == pytest.approx(9.001)
    (tmp_path / "plan.3").write_text("0.001: (navigate robot1 a b) [9.0]\n0.5: (gra")
    assert best_plan(tmp_path).makespan == pytest.approx(9.001)
    assert best_plan(tmp_path / "none") is None


def test_the_backend_runs_the_driver_with_the_interpreter_of_gisdsl(tmp_path, monkeypatch):
    backend = TfdBackend()
    paths = {k: tmp_path / k for k in ("translate", "preprocess", "search")}
    monkeypatch.setattr(backend, "installed_path", lambda key: paths[key])
    argv = backend.command(Path("d.pddl"), Path("p.pddl"), 10, 1, tmp_path, False, None)
    assert argv[:2] == [sys.executable, tfd_driver.__file__]
    assert argv[argv.index("--deadline") + 1] == "10" and "--anytime" not in argv
    assert argv[-2:] == ["d.pddl", "p.pddl"]
    assert "--anytime" in backend.command(Path("d"), Path("p"), 2.5, 1, tmp_path, True, None)


# --------------------------------------------------------------------------- the three stages

def test_the_three_stages_run_in_order_and_the_plan_file_is_the_result(tmp_path):
    argv = stages(tmp_path / "bin", search=(
        "assert sys.stdin.read() == 'pre' and ARGS[-2:] == ['p', 'plan'], ARGS\n"
        "pathlib.Path('plan').write_text(PLAN)"))
    run = drive(tmp_path, argv)
    assert run.returncode == tfd_driver.EXIT_PLAN, run.stderr
    assert (tmp_path / "run" / "output.sas").read_text() == "sas"
    assert "translate exited 0" in run.stderr and "search exited 0" in run.stderr
    outcome = TfdBackend().interpret(run, tmp_path / "run", 30, False)
    assert outcome.status is Status.SOLVED and len(outcome.plan) == 2


def test_the_translator_gets_a_fixed_hash_seed_so_its_output_does_not_vary(tmp_path):
    argv = stages(tmp_path / "bin", translate=(
        "pathlib.Path('output.sas').write_text(os.environ['PYTHONHASHSEED'])"))
    assert drive(tmp_path, argv).returncode == 0
    assert (tmp_path / "run" / "output.sas").read_text() == "0"


def test_a_failing_translator_ends_the_run_and_its_exception_is_the_reason(tmp_path):
    argv = stages(tmp_path / "bin", translate="raise TypeError(\"unhashable type: 'Assign'\")")
    run = drive(tmp_path, argv)
    assert run.returncode == tfd_driver.EXIT_STAGE_FAILED
    assert not (tmp_path / "run" / "output").exists()  # preprocess never ran
    outcome = TfdBackend().interpret(run, tmp_path / "run", 30, False)
    assert outcome.status is Status.ERROR
    assert "translate stage failed" in outcome.message
    assert "TypeError: unhashable type: 'Assign'" in outcome.message


def test_a_search_that_exhausts_its_space_is_no_plan_and_not_a_proof(tmp_path):
    argv = stages(tmp_path / "bin", search="sys.exit(1)")
    run = drive(tmp_path, argv)
    assert run.returncode == tfd_driver.EXIT_NO_PLAN
    outcome = TfdBackend().interpret(run, tmp_path / "run", 30, False)
    assert outcome.status is Status.ERROR and "not a proof" in outcome.message


def test_an_unreachable_goal_found_by_the_translator_is_unsolvable(tmp_path):
    argv = stages(tmp_path / "bin", translate=(
        "print('No relaxed solution! Generating unsolvable task...')\n"
        "pathlib.Path('output.sas').write_text('sas')"), search="sys.exit(1)")
    outcome = TfdBackend().interpret(drive(tmp_path, argv), tmp_path / "run", 30, False)
    assert outcome.status is Status.UNSOLVABLE


@pytest.mark.parametrize("hung", [pytest.param("translate", marks=pytest.mark.slow),
                                  pytest.param("preprocess", marks=pytest.mark.slow), "search"])
def test_one_deadline_covers_the_three_stages_and_ends_the_stage_that_runs_over(tmp_path, hung):
    sleeper = ("pathlib.Path(os.environ.get('X', 'pid')).write_text(str(os.getpid()))\n"
               "time.sleep(120)")
    kinds = {"translate": "pathlib.Path('output.sas').write_text('sas')",
             "preprocess": "sys.stdin.read(); pathlib.Path('output').write_text('pre')",
             "search": "pathlib.Path('plan').write_text(PLAN)"}
    kinds[hung] = sleeper
    t0 = time.monotonic()
    run = drive(tmp_path, stages(tmp_path / "bin", **kinds), deadline=1.5)
    assert time.monotonic() - t0 < 25  # the deadline, not the 120 s sleep
    assert run.returncode == tfd_driver.EXIT_DEADLINE, run.stderr
    assert f"deadline reached in the {hung} stage" in run.stderr
    pid = int((tmp_path / "run" / "pid").read_text())
    assert not alive(pid)
    outcome = TfdBackend().interpret(run, tmp_path / "run", 1.5, False)
    assert outcome.status is Status.TIMEOUT and hung in outcome.message


def test_in_anytime_mode_the_plans_written_before_the_deadline_count(tmp_path):
    argv = stages(tmp_path / "bin", search=(
        "assert 'a' in ARGS\npathlib.Path('plan.1').write_text(PLAN)\ntime.sleep(120)"))
    run = drive(tmp_path, argv + ["--anytime"], deadline=1.5)
    assert run.returncode == tfd_driver.EXIT_PLAN, run.stderr
    outcome = TfdBackend().interpret(run, tmp_path / "run", 1.5, True)
    assert outcome.status is Status.SOLVED and "deadline after 1 plan" in outcome.message


def test_bad_driver_arguments_are_a_usage_error(tmp_path):
    run = run_isolated([sys.executable, tfd_driver.__file__, "--deadline", "x"], tmp_path, 30)
    assert run.returncode == tfd_driver.EXIT_USAGE


# --------------------------------------------------------------------------- nextflap's exit codes

def finished(code: int, stdout: str = "", stderr: str = "") -> Finished:
    return Finished(argv=("gisdsl-nextflap",), returncode=code, stdout=stdout, stderr=stderr,
                    wall_time=1.0, killed_at_limit=False)


@pytest.mark.parametrize("code, stderr, status, words", [
    (3, "NextFLAP: search space exhausted without a plan", Status.ERROR, "not a proof"),
    (4, "NextFLAP: deadline reached without a plan", Status.TIMEOUT, "deadline reached"),
    (1, "NextFLAP error: Type robot undefined", Status.ERROR, "Type robot undefined"),
    (1, "NextFLAP error: Goals not reached", Status.UNSOLVABLE, "relaxed reachability"),
    (2, "gisdsl-nextflap: bad --timeout", Status.CRASHED, "refused its arguments"),
    (-11, "", Status.CRASHED, "code -11"),
])
def test_nextflaps_exit_codes_become_statuses_with_their_reason(code, stderr, status, words):
    outcome = NextflapBackend().interpret(finished(code, stderr=stderr), Path("."), 10, False)
    assert outcome.status is status and words in outcome.message


def test_the_last_plan_nextflap_printed_is_the_result():
    out = ("; plan 1 makespan 12\n" + PLAN + "; found after 0.5 s of CPU time\n"
           "; plan 2 makespan 10\n0.000: (navigate robot1 a b) [10.000]\n")
    outcome = NextflapBackend().interpret(finished(0, out), Path("."), 10, True)
    assert outcome.status is Status.SOLVED and len(outcome.plan) == 1
    assert NextflapBackend().interpret(finished(0, "; nothing"), Path("."), 10, False).status \
        is Status.ERROR


def test_nextflap_gets_its_cpu_limit_and_the_wall_clock_deadline(monkeypatch):
    backend = NextflapBackend()
    monkeypatch.setattr(backend, "executable", lambda: "/x/gisdsl-nextflap")
    argv = backend.command(Path("d"), Path("p"), 10, 1, Path("."), False, None)
    assert argv == ["/x/gisdsl-nextflap", "d", "p", "--timeout", "10", "--deadline", "10"]
    assert backend.command(Path("d"), Path("p"), 10, 1, Path("."), True, None)[-1] == "--anytime"


def test_other_search_options_replace_the_studys_when_given(tmp_path):
    argv = stages(tmp_path / "bin", search=(
        "assert ARGS == ['x', 'X', 'p', 'plan'], ARGS\npathlib.Path('plan').write_text(PLAN)"))
    run = drive(tmp_path, argv + ["--option", "x", "--option", "X"])
    assert run.returncode == tfd_driver.EXIT_PLAN, run.stderr
    backend = TfdBackend(options=("x", "X"))
    backend.installed_path = lambda key: tmp_path / key
    command = backend.command(Path("d"), Path("p"), 10, 1, tmp_path, False, None)
    assert [a for a in command if a.startswith("--option")] == ["--option=x", "--option=X"]
