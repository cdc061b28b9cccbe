"""Ctrl-C (or SIGTERM) on a running portfolio: every member's planner is killed at once
(they run in threads, which the signal does not reach), and `plan` exits 130 as every
command does.

Real planners (kairos, LPG, Aries) in a real `gisdsl plan` process, interrupted with
SIGINT once its members have started; the deadline is far beyond the test's bounds, so
a portfolio that waited for its members would fail here."""

from __future__ import annotations

import contextlib
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gisdsl.planners.processes import proc_table

ROOT = Path(__file__).resolve().parents[2]
SITE = ROOT / "examples" / "grippers_extended.gis"
GISDSL = [sys.executable, "-c", "from gisdsl.cli import main; main()"]
DEADLINE = 600  # the portfolio's timeout: no bound of this test comes near it


def planner_sessions(pid: int) -> dict[int, int]:
    """The processes below `pid` that run in a session of their own (the planners: every
    run gets a new session), each with its session id."""
    table = proc_table()
    below, stack = set(), [pid]
    while stack:
        parent = stack.pop()
        for child, info in table.items():
            if info.ppid == parent and child not in below:
                below.add(child)
                stack.append(child)
    own = table[pid].sid if pid in table else None
    return {p: table[p].sid for p in below if table[p].sid != own and not table[p].zombie}


def alive_of(sessions: dict[int, int]) -> list[int]:
    """The processes of `sessions` that still exist in the same session (a pid reused by a
    stranger is not one of them) and are not zombies."""
    table = proc_table(list(sessions))
    return [p for p, sid in sessions.items()
            if p in table and table[p].sid == sid and not table[p].zombie]


def watch(proc, seen: dict[int, int], ready, bound: float = 120) -> None:
    """Note the planners' sessions below `proc` into `seen` until `ready()` or `proc` ends
    (or `bound` seconds pass: the test's asserts then say what was missing)."""
    end = time.monotonic() + bound
    while proc.poll() is None and time.monotonic() < end:
        seen.update(planner_sessions(proc.pid))
        if ready():
            return
        time.sleep(0.05)


def _signals_as_a_terminal() -> None:
    """A suite started in the background runs with SIGINT ignored, and a child inherits
    that (then rightly ignores Ctrl-C): the child gets SIGINT as a terminal gives it."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@contextlib.contextmanager
def gisdsl(args: list[str], cwd: Path):
    """`gisdsl ARGS` running, killed on the way out if it is still running."""
    proc = subprocess.Popen(GISDSL + args, cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            preexec_fn=_signals_as_a_terminal)
    try:
        yield proc
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def interrupt(proc, sig: int = signal.SIGINT) -> str:
    """Send `sig` and wait for the command to end: what it said on stderr."""
    proc.send_signal(sig)
    return proc.communicate(timeout=60)[1]


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_ctrl_c_or_sigterm_kills_every_member_of_a_running_portfolio_and_exits_130(tmp_path,
                                                                                   sig):
    seen: dict[int, int] = {}
    with gisdsl(["plan", str(SITE), "--planners", "kairos,lpg,aries", "--anytime",
                 "--timeout", str(DEADLINE)], tmp_path) as proc:
        watch(proc, seen, lambda: len(set(seen.values())) >= 3 and alive_of(seen))
        assert proc.poll() is None, "the portfolio ended before it was interrupted"
        assert len(set(seen.values())) >= 3, f"not every member started: {seen}"
        time.sleep(1.0)  # the members well under way
        seen.update(planner_sessions(proc.pid))
        assert alive_of(seen), "no member was running when interrupted"
        err = interrupt(proc, sig)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert alive_of(seen) == []


def running_lpg(sessions: dict[int, int]) -> bool:
    """Whether LPG, only a member of the portfolio here, runs in one of `sessions`."""
    for pid in alive_of(sessions):
        try:
            if b"lpg" in Path(f"/proc/{pid}/cmdline").read_bytes():
                return True
        except OSError:
            continue
    return False


def stored(db: Path) -> int:
    import sqlite3

    if not db.exists():
        return 0
    try:
        with sqlite3.connect(db, timeout=5) as con:
            return con.execute("SELECT COUNT(*) FROM run").fetchone()[0]
    except sqlite3.OperationalError:  # not created yet
        return 0


@pytest.mark.slow
def test_ctrl_c_on_a_campaign_of_a_portfolio_kills_its_members_and_keeps_the_stored_runs(tmp_path):
    """kairos's runs are stored at once; each portfolio run (LPG anytime: the whole
    deadline) is running when Ctrl-C comes. The workers end, and the members with them."""
    db = tmp_path / "r.sqlite"
    seen: dict[int, int] = {}
    with gisdsl(["validate", str(ROOT / "examples" / "product_a.gis"), "--planners",
                 "kairos,portfolio:kairos+lpg", "--nps", "1", "--scenes", "2", "--timeout",
                 str(DEADLINE), "--jobs", "2", "--db", str(db), "--quiet"], tmp_path) as proc:
        watch(proc, seen, lambda: stored(db) >= 1 and running_lpg(seen))
        assert proc.poll() is None and stored(db) >= 1, "no run stored before the Ctrl-C"
        assert running_lpg(seen), "no portfolio run was under way"
        before = stored(db)
        err = interrupt(proc)
    assert proc.returncode == 130, err
    assert "Resume with:" in err and "portfolio:kairos+lpg" in err
    assert alive_of(seen) == []
    assert stored(db) >= before
