"""External planners declared in gisdsl-planners.toml, exercised with fake planners: every
way a planner can fail becomes a status, never an exception or a hang."""

from __future__ import annotations

import time

import psutil
import pytest

from gisdsl import planners
from gisdsl.planners import PlanTask, Status, run_task
from gisdsl.planners.command import CommandBackend
from planner_testkit import fake_command, read, toml_entry


@pytest.fixture
def tiny(domain_text):
    return lambda planner, **kw: PlanTask(planner, domain_text, read("gpp-tiny.pddl"), **kw)


def test_a_fake_planner_that_sleeps_forever_is_killed_at_the_timeout_leaving_no_process(
        planners_toml, tiny, tmp_path):
    pidfile = tmp_path / "pids"
    planners_toml(toml_entry("sleeper", fake_command("sleep", str(pidfile))))
    t0 = time.monotonic()
    result = run_task(tiny("sleeper", timeout=0.5))
    assert result.status is Status.TIMEOUT
    assert time.monotonic() - t0 < 0.5 + 1.1 + 1.0 + 1.0  # timeout, grace, SIGTERM grace, slack
    for pid in map(int, pidfile.read_text().split()):
        try:
            assert psutil.Process(pid).status() == psutil.STATUS_ZOMBIE
        except psutil.NoSuchProcess:
            pass


@pytest.mark.parametrize("mode, status, words", [
    ("crash", Status.CRASHED, "RuntimeError"),
    ("segfault", Status.CRASHED, "SIGSEGV"),
    ("garbage", Status.ERROR, "without printing a plan"),
    ("broken-line", Status.ERROR, "unreadable plan"),
    ("bad-plan", Status.INVALID, "unsatisfied precondition"),
])
def test_fake_planners_that_fail_are_recorded_with_the_right_status(planners_toml, tiny, mode,
                                                                     status, words):
    planners_toml(toml_entry("fake", fake_command(mode)))
    result = run_task(tiny("fake", timeout=10))
    assert result.status is status, result.message
    assert words in result.message
    if status is Status.INVALID:
        assert result.val_ok is False and result.plan is not None
        assert "connect" in result.val_reason


def test_a_fake_planner_with_a_valid_plan_is_solved_and_validated(planners_toml, tiny):
    planners_toml(toml_entry("fake", fake_command("good-plan"), version="0.1"))
    result = run_task(tiny("fake", timeout=10, seed=7))
    assert result.status is Status.SOLVED and result.val_ok is True
    assert result.validator == "VAL"
    assert (result.n_actions, result.n_updates, result.makespan) == (3, 0, 12.002)
    assert result.version == "0.1" and result.seed == 7 and result.anytime is False


def test_the_plan_placeholder_reads_the_plan_from_that_file(planners_toml, tiny):
    planners_toml(toml_entry("fake", fake_command("plan-file", "{plan}")))
    result = run_task(tiny("fake"))
    assert result.status is Status.SOLVED and result.n_actions == 3


def test_configured_exit_codes_and_patterns_give_their_status(planners_toml, tiny):
    planners_toml(toml_entry("proves", fake_command("exit", "10"), exit_codes={10: "unsolvable"})
                  + toml_entry("oom", fake_command("garbage"), patterns={"memory": "FakePlan"}))
    assert run_task(tiny("proves")).status is Status.UNSOLVABLE
    assert run_task(tiny("oom")).status is Status.MEMORY


def test_a_memory_limit_turns_a_hog_into_a_memory_status(planners_toml, tiny):
    planners_toml(toml_entry("hog", fake_command("memory")))
    result = run_task(tiny("hog", memory_mb=200, timeout=20))
    assert result.status is Status.MEMORY


def test_a_missing_binary_is_unavailable_with_the_reason(planners_toml, tiny):
    planners_toml(toml_entry("optic-local", ["optic-that-is-not-installed", "{domain}", "{problem}"]))
    backend = planners.get_backend("optic-local")
    assert backend.available() == (False, "`optic-that-is-not-installed` is not on PATH")
    result = run_task(tiny("optic-local"))
    assert result.status is Status.UNAVAILABLE and "not on PATH" in result.message


def test_an_unknown_planner_is_unavailable_with_a_suggestion(tiny):
    result = run_task(tiny("kairoz"))
    assert result.status is Status.UNAVAILABLE
    assert "did you mean `kairos`" in result.message


def test_placeholders_are_filled_in_as_separate_arguments(tmp_path):
    backend = CommandBackend("echo", ["echo", "{domain}", "--t={timeout}", "{seed}", "{timeout_int}"])
    d = tmp_path / "d.pddl"
    argv = backend.command(d, d, 2.5, 3, tmp_path, False, None)
    assert argv[1:] == [str(d.resolve()), "--t=2.5", "3", "3"]


def test_an_unknown_placeholder_is_a_configuration_problem(planners_toml):
    planners_toml(toml_entry("bad", ["optic", "{domian}"]) + toml_entry("ok", ["optic"]))
    problems = [d.message for d in planners.planner_problems()]
    assert any("unknown placeholder {domian}" in m for m in problems)
    assert "ok" in planners.backends() and "bad" not in planners.backends()


def test_a_broken_toml_file_is_reported_and_the_builtins_stay(planners_toml):
    planners_toml("[planners.x\ncommand = ")
    assert any("cannot read it" in d.message for d in planners.planner_problems())
    assert {"kairos", "lpg", "aries"} <= set(planners.backends())


def test_a_toml_planner_named_like_a_builtin_clashes_and_the_builtin_wins(planners_toml):
    path = planners_toml(toml_entry("kairos", ["optic"]))
    problems = planners.planner_problems()
    assert [d.code for d in problems] == ["planner-clash"]
    assert str(path) in problems[0].message
    assert type(planners.backends()["kairos"]).__name__ == "KairosBackend"


def test_a_builtin_backend_whose_binary_is_missing_is_unavailable_with_the_reason(tiny, monkeypatch):
    from gisdsl.planners.lpg import LpgBackend

    lpg = LpgBackend()
    monkeypatch.setattr(lpg, "locate", lambda: None)
    ok, reason = lpg.available()
    assert not ok and "lpg" in reason
    result = run_task(tiny("lpg"), backend=lpg)
    assert result.status is Status.UNAVAILABLE and result.message == reason
