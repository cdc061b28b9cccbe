"""A planner process can neither hang nor outlive its run: the hard limit kills the whole
process group, whatever the planner does with SIGTERM."""

from __future__ import annotations

import os
import sys
import time

import psutil
import pytest

from gisdsl.planners.isolate import become_subreaper, cpu_backstop, grace_for, run_isolated
from planner_testkit import fake_command


def _alive(pid: int) -> bool:
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def _group_members(pgid: int) -> list[int]:
    members = []
    for proc in psutil.process_iter(["pid", "status"]):
        try:
            if proc.info["status"] != psutil.STATUS_ZOMBIE and psutil.os.getpgid(proc.pid) == pgid:
                members.append(proc.pid)
        except (psutil.Error, ProcessLookupError, OSError):
            continue
    return members


def test_a_planner_that_sleeps_forever_is_killed_with_its_children(tmp_path):
    pidfile = tmp_path / "pids"
    t0 = time.monotonic()
    run = run_isolated(fake_command("sleep", str(pidfile)), tmp_path, limit=0.5)
    elapsed = time.monotonic() - t0
    assert run.killed_at_limit
    assert elapsed < 0.5 + 1.0 + 1.0  # the limit, SIGTERM's grace, slack
    leader, child = map(int, pidfile.read_text().split())
    assert leader != child
    deadline = time.monotonic() + 2
    while (_alive(leader) or _alive(child)) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _alive(leader) and not _alive(child)
    assert _group_members(leader) == []


def test_children_left_running_by_a_finished_planner_are_killed(tmp_path):
    script = ("import subprocess, sys; p = subprocess.Popen([sys.executable, '-c', "
              "'import time; time.sleep(100)']); print(p.pid)")
    run = run_isolated([sys.executable, "-c", script], tmp_path, limit=10)
    assert run.returncode == 0 and not run.killed_at_limit
    orphan = int(run.stdout.split()[0])
    deadline = time.monotonic() + 2
    while _alive(orphan) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _alive(orphan)


def test_output_goes_to_files_so_a_chatty_planner_cannot_block(tmp_path):
    script = "import sys; sys.stdout.write('x' * 5_000_000); sys.stderr.write('e' * 100_000)"
    run = run_isolated([sys.executable, "-c", script], tmp_path, limit=20)
    assert len(run.stdout) == 5_000_000 and len(run.stderr) == 100_000
    assert len(run.stdout_tail) < 2100


def test_arguments_are_passed_as_a_list_without_a_shell(tmp_path):
    run = run_isolated([sys.executable, "-c", "import sys; print(sys.argv[1])", "$HOME; rm -rf /"],
                       tmp_path, limit=10)
    assert run.stdout.strip() == "$HOME; rm -rf /"


def test_the_memory_limit_stops_a_planner_that_allocates_without_end(tmp_path):
    run = run_isolated(fake_command("memory"), tmp_path, limit=20, memory_mb=200)
    assert not run.killed_at_limit
    assert "MemoryError" in run.stderr


def test_a_missing_program_raises_oserror_for_the_backend_to_report(tmp_path):
    with pytest.raises(FileNotFoundError):
        run_isolated(["/nonexistent/planner"], tmp_path, limit=1)


def test_the_grace_beyond_a_planners_own_timeout_is_small():
    assert grace_for(1) == pytest.approx(1.05)
    assert grace_for(10) == pytest.approx(1.5)
    assert grace_for(600) == 5.0


def _wait_gone(pid: int, seconds: float = 3.0) -> bool:
    deadline = time.monotonic() + seconds
    while _alive(pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    return not _alive(pid)


def test_a_grandchild_that_leaves_the_session_after_a_double_fork_is_killed(tmp_path):
    pidfile = tmp_path / "escaped"
    run = run_isolated(fake_command("escape", str(pidfile)), tmp_path, limit=20)
    assert run.returncode == 0 and not run.killed_at_limit
    escaped = int(pidfile.read_text())
    assert _wait_gone(escaped, 0.5), "the escaped grandchild outlived its run"


def test_the_isolating_process_is_the_subreaper_of_what_escapes():
    assert become_subreaper() is sys.platform.startswith("linux")


def test_the_cpu_time_counts_the_whole_tree_and_the_escaped_grandchild(tmp_path):
    run = run_isolated(fake_command("burn", "0.4"), tmp_path, limit=60)
    assert run.returncode == 0
    assert run.cpu_time >= 0.8 - 0.05  # the planner and its child, 0.4 s each
    pidfile = tmp_path / "escaped"
    run = run_isolated(fake_command("escape", str(pidfile), "0.6"), tmp_path, limit=60)
    # the grandchild left the planner's session, burnt 0.6 s and ended: the subreaper
    # reaped it, and its time is the run's
    assert run.returncode == 0 and run.cpu_time >= 0.6 - 0.05


@pytest.mark.parametrize("cpu_limit", [None, 60.0], ids=["wall clock", "cpu clock"])
def test_the_cpu_time_of_a_planner_that_ends_by_itself_is_counted_once(tmp_path, cpu_limit):
    # the leader's wait4 time once held what its last reading had already counted: 2x
    run = run_isolated(fake_command("burn", "0.4"), tmp_path, limit=60, cpu_limit=cpu_limit)
    assert run.returncode == 0
    assert 0.8 - 0.05 <= run.cpu_time < 0.8 + 0.4  # two interpreters' start-up at most


def test_a_cpu_limit_stops_a_busy_planner_by_its_cpu_time_not_its_wall_time(tmp_path):
    run = run_isolated(fake_command("burn", "30"), tmp_path, limit=120, cpu_limit=0.5)
    assert run.killed_at_limit and run.stopped_by == "cpu"
    assert 0.5 <= run.cpu_time < 0.5 + 1.0  # a poll's worth past the limit, both processes


def test_a_planner_that_sleeps_under_a_cpu_limit_meets_the_wall_clock_backstop(tmp_path):
    pidfile = tmp_path / "pids"
    run = run_isolated(fake_command("sleep", str(pidfile)), tmp_path, limit=0.5, cpu_limit=100)
    assert run.killed_at_limit and run.stopped_by == "backstop"
    assert run.cpu_time < 100
    for pid in map(int, pidfile.read_text().split()):
        assert _wait_gone(pid)


def test_the_backstop_of_a_cpu_limit_leaves_room_for_a_loaded_machine():
    assert cpu_backstop(10) == pytest.approx(51.5)  # a fifth of a core still gets its 10 s


def test_a_pid_seen_in_a_run_and_reused_by_a_stranger_is_not_taken_for_the_run():
    from gisdsl.planners.isolate import _Proc, _Tree

    me = os.getpid()
    tree = _Tree(leader=50_001)
    tree.seen |= {50_002, 50_003}
    table = {me: _Proc(1, me, me, False, 0.0, 0.0),
             50_001: _Proc(me, 50_001, 50_001, False, 1.0, 0.0),     # the leader
             50_002: _Proc(50_001, 50_001, 50_001, False, 1.0, 0.0),  # its child
             50_003: _Proc(7, 7, 7, False, 1.0, 0.0),                 # reused by a stranger
             50_004: _Proc(me, 50_004, 50_004, False, 1.0, 0.0)}      # escaped to us
    assert tree.members(table) == {50_001, 50_002, 50_004}


def test_stop_runs_kills_the_runs_of_the_threads_named_and_the_ones_they_start_after(tmp_path):
    """What the portfolio does on Ctrl-C: its threads' planners die at once, and a planner
    such a thread starts afterwards is killed as it starts; another thread's run is left."""
    import threading

    from gisdsl.planners.isolate import release, stop_runs

    sleeper = [sys.executable, "-c", "import time; time.sleep(600)"]
    finished: dict[str, object] = {}
    started = threading.Event()

    def member(name: str, runs: int) -> None:
        started.set()
        for n in range(runs):
            (tmp_path / f"{name}{n}").mkdir()
            finished[f"{name}{n}"] = run_isolated(sleeper, tmp_path / f"{name}{n}", limit=600)

    stopped = threading.Thread(target=member, args=("stopped", 2))
    other = threading.Thread(target=member, args=("other", 1))
    stopped.start()
    other.start()
    started.wait()
    while not (tmp_path / "stopped0" / ".stdout").exists():
        time.sleep(0.02)
    try:
        stop_runs([stopped.ident])
        stopped.join(60)
        assert not stopped.is_alive()
        assert finished["stopped0"].returncode == -9 and finished["stopped1"].returncode == -9
        assert not finished["stopped0"].killed_at_limit
        assert other.is_alive() and "other0" not in finished
    finally:
        release([stopped.ident])
        stop_runs([other.ident])
        other.join(60)
        release([other.ident])
    assert finished["other0"].returncode == -9
