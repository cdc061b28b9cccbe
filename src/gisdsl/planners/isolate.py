"""Run one planner process so that it can neither hang nor take its caller down.

Every run has its own process group and session (`start_new_session=True`) and working
directory, argument lists and no shell, output into files (no pipe can fill up), a hard
limit after which the whole group gets SIGTERM and, a moment later, SIGKILL, and an
address-space limit. Of the output, gisdsl keeps the last OUTPUT_KEPT bytes of each
stream (a planner printing without end costs it no more); the plans in it are read while
the planner runs, by the caller's `on_poll` (the plan stream, planners/stream.py).

On Linux the isolating process makes itself a child subreaper (`PR_SET_CHILD_SUBREAPER`),
so a planner process that leaves its group and session (setsid, double fork) is re-parented
to it instead of to init: it stays visible as a descendant, its CPU time is counted, and it
is killed and reaped when the run ends, like everything else the planner started.

The limit is wall-clock time (`limit`), or CPU time of the planner's whole process tree
(`cpu_limit`), with `limit` then a wall-clock backstop for a planner that sleeps or waits.
The CPU time is what the kernel reports for every process of the tree, read from /proc
while they run and from wait4(2) when they are reaped: user + system time, of the leader,
of every descendant its processes waited for, and of every escaped descendant this process
reaped as their subreaper. A descendant whose parent discards its exit status (SIGCHLD
ignored) is counted only as far as it was seen alive. Under a CPU limit the known processes
are read every POLL seconds and the whole of /proc every DISCOVER seconds (a process found
late loses no CPU time: its counters start at its birth); under the wall clock /proc is read
only at the end of a run, and only when a process may be left.
"""

from __future__ import annotations

import ctypes
import os
import resource
import select
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Callable, Iterable, Mapping, Sequence

import attrs

from gisdsl.planners.processes import ProcInfo as _Proc
from gisdsl.planners.processes import proc_table as _proc_table
from gisdsl.planners.processes import rusage_cpu as _rusage_cpu

TAIL_CHARS = 2000
OUTPUT_KEPT = 8 << 20  # bytes of each output stream a finished run keeps (its end)
TERM_GRACE = 1.0  # seconds between SIGTERM and SIGKILL
POLL = 0.1  # seconds between two readings of the known processes under a CPU limit
DISCOVER = 1.0  # seconds between two readings of the whole of /proc under a CPU limit
PR_SET_CHILD_SUBREAPER = 36
CLOCKS = ("wall", "cpu")


def grace_for(timeout: float) -> float:
    """How long past its own timeout flag a planner may run before the hard kill:
    enough to print the plan it has, never more than a few seconds."""
    return min(5.0, 1.0 + 0.05 * timeout)


def cpu_backstop(timeout: float) -> float:
    """The wall-clock backstop of a CPU-time limit: a planner that sleeps or waits on a lock
    is still ended, and one that gets a fifth of a core (a load of 13 on 2 cores was
    measured on the development machine) still gets its whole CPU time."""
    return 5.0 * timeout + grace_for(timeout)


@attrs.frozen
class Finished:
    """How a process ended: exit code (negative: killed by that signal), its output (the
    last OUTPUT_KEPT bytes of each stream), the wall-clock time, whether the hard limit
    killed it, the CPU time of its whole process tree (None where it cannot be measured),
    and which limit stopped it ("wall", "cpu", "backstop", or None). `plans` are the plans
    its plan stream read (`planners.plans.FoundPlan`, improving; None: no stream read
    them), `unreadable` why a plan line could not be read, if one could not."""

    argv: tuple[str, ...]
    returncode: int
    stdout: str
    stderr: str
    wall_time: float
    killed_at_limit: bool
    cpu_time: float | None = None
    stopped_by: str | None = None
    plans: tuple | None = None
    unreadable: str | None = None

    @property
    def signal(self) -> int | None:
        return -self.returncode if self.returncode < 0 else None

    @property
    def stdout_tail(self) -> str:
        return tail(self.stdout)

    @property
    def stderr_tail(self) -> str:
        return tail(self.stderr)


def tail(text: str, chars: int = TAIL_CHARS) -> str:
    return text if len(text) <= chars else "..." + text[-chars:]


def last_line(text: str) -> str:
    """The last non-empty line of a planner's output: usually why it stopped."""
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    return lines[-1][:200] if lines else ""


def _limit_memory(limit_bytes: int) -> None:
    resource.setrlimit(resource.RLIMIT_AS, (limit_bytes, limit_bytes))


# --------------------------------------------------------------------------- the process tree

_subreaper_state: bool | None = None


def become_subreaper() -> bool:
    """Make this process the child subreaper of its descendants (Linux; once per process).
    False where the call does not exist or fails: escaped descendants then go to init."""
    global _subreaper_state
    if _subreaper_state is None:
        _subreaper_state = False
        if sys.platform.startswith("linux"):
            try:
                libc = ctypes.CDLL(None, use_errno=True)
                _subreaper_state = libc.prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) == 0
            except (OSError, AttributeError):  # pragma: no cover - no libc prctl
                pass
    return _subreaper_state


_runs_lock = threading.Lock()
_active: dict[int, "_Tree"] = {}  # leader pid -> the run's tree, for every run in progress
_stopped: set[int] = set()  # threads whose runs are stopped (`stop_runs`)


def stop_runs(threads: Iterable[int]) -> None:
    """Kill every run in progress that one of `threads` started, and every run they start
    until `release`: what a caller of several runs at once (the portfolio's threads) does
    when it is interrupted, since a signal reaches only the main thread. Each run's own
    thread then sees its leader die and ends the rest of its tree as at a limit."""
    with _runs_lock:
        _stopped.update(threads)
        trees = [t for t in _active.values() if t.thread in _stopped]
    for tree in trees:
        tree.kill()


def release(threads: Iterable[int]) -> None:
    """Forget stopped threads once they have ended (a thread id is reused)."""
    with _runs_lock:
        _stopped.difference_update(threads)


class _Tree:
    """The processes of one run: the leader, its descendants, and the processes that left
    its session and were re-parented to this process (the subreaper)."""

    def __init__(self, leader: int):
        self.leader = leader
        self.me = os.getpid()
        self.thread = threading.get_ident()  # the thread that watches it (`stop_runs`)
        self.seen: set[int] = {leader}
        self.reaped_cpu = 0.0  # wait4 times of the direct children reaped so far
        # own + waited time of each live member at the last look; a member reaped here
        # leaves it, since its wait4 time (in reaped_cpu) already holds all of it
        self.live_cpu: dict[int, float] = {}
        self.returncode: int | None = None

    def members(self, table: dict[int, _Proc]) -> set[int]:
        """The run's processes alive (or zombie) now."""
        own_sid = table[self.me].sid if self.me in table else None
        roots = {p for p in self.seen if p in table}
        with _runs_lock:
            alone = len(_active) <= 1
            for pid, info in table.items():
                if info.ppid != self.me or pid in roots:
                    continue
                if info.sid == own_sid:  # started by the caller itself (not in a new session)
                    continue
                # an escaped process of this run's session, or, while this is the only run
                # in progress, any process that left its session for a new one
                if info.sid == self.leader or alone:
                    roots.add(pid)
        children: dict[int, list[int]] = {}
        for pid, info in table.items():
            children.setdefault(info.ppid, []).append(pid)
        found, stack = set(), list(roots)
        while stack:
            pid = stack.pop()
            if pid in found or pid == self.me:
                continue
            found.add(pid)
            stack.extend(children.get(pid, ()))
        # every process of the run descends from this process (its subreaper) or is in the
        # run's group or session (which no stranger can join): a pid seen before that now
        # belongs to a stranger (pids are reused) is neither, and is left alone
        found = {p for p in found if self.leader in (table[p].pgid, table[p].sid)
                 or self._descends(p, table)}
        self.seen |= found
        return found

    def _descends(self, pid: int, table: dict[int, _Proc]) -> bool:
        for _ in range(len(table) + 1):
            parent = table[pid].ppid if pid in table else None
            if parent == self.me:
                return True
            if parent is None or parent <= 1:
                return False
            pid = parent
        return False

    def look(self, everything: bool = True) -> set[int]:
        """Reap what of the run has ended, measure the rest; the members still to wait for
        (alive, or a zombie that this process or another member will reap). `everything`:
        read the whole of /proc (finds new and escaped processes), else the known ones."""
        table = _proc_table(None if everything else self.seen | {self.me})
        if not table:  # no /proc (not Linux): only the leader is known
            return set() if self._reap(self.leader) or self.returncode is not None \
                else {self.leader}
        members = self.members(table)
        for pid in sorted(members):
            if table[pid].ppid == self.me and self._reap(pid):
                members.discard(pid)
        self.live_cpu = {p: table[p].cpu + table[p].waited for p in members}
        return {p for p in members
                if not table[p].zombie or table[p].ppid in members or table[p].ppid == self.me}

    def _reap(self, pid: int) -> bool:
        """wait4 a direct child without blocking; True when it was reaped."""
        try:
            got, status, usage = os.wait4(pid, os.WNOHANG)
        except ChildProcessError:
            return False
        if got == 0:
            return False
        self.reaped_cpu += _rusage_cpu(usage)
        self.live_cpu.pop(pid, None)
        if pid == self.leader:
            self.returncode = os.waitstatus_to_exitcode(status)
        return True

    @property
    def cpu(self) -> float:
        return self.reaped_cpu + sum(self.live_cpu.values())

    def signal_all(self, members: set[int], sig: int) -> None:
        try:
            os.killpg(self.leader, sig)
        except (ProcessLookupError, PermissionError):
            pass
        for pid in members:
            try:
                os.kill(pid, sig)
            except (ProcessLookupError, PermissionError):
                pass

    def kill(self) -> None:
        """SIGKILL the run's group and what of it is known to be in its group or session,
        from another thread than the one that watches it: nothing is reaped here."""
        try:
            known = tuple(self.seen)
        except RuntimeError:  # pragma: no cover - grown by its thread meanwhile
            known = (self.leader,)
        table = _proc_table(known)
        self.signal_all({p for p, info in table.items()
                         if self.leader in (info.pgid, info.sid)}, signal.SIGKILL)

    def surely_over(self) -> bool:
        """Nothing of the run can be left, known without reading /proc: the leader is reaped,
        its group is empty, and this process has no child at all (a living descendant would
        be one of its children, or below one: it is their subreaper)."""
        if self.returncode is None or not _subreaper_state:
            return False
        try:
            os.killpg(self.leader, 0)
            return False
        except ProcessLookupError:
            pass
        except PermissionError:  # pragma: no cover - another user's group: not ours
            return False
        try:
            os.waitid(os.P_ALL, 0, os.WEXITED | os.WNOHANG | os.WNOWAIT)
        except ChildProcessError:
            return True
        return False

    def end(self, grace: float = TERM_GRACE) -> None:
        """SIGTERM every member, SIGKILL what is left after `grace`, reap what is ours."""
        if self.surely_over():
            # nothing is alive: a reading of a member that ended since is in the wait4 time
            # of whoever reaped it, so it must not count again
            self.live_cpu.clear()
            return
        members = self.look()
        if not members:
            return
        self.signal_all(members, signal.SIGTERM)
        deadline = time.monotonic() + grace
        while members and time.monotonic() < deadline:
            time.sleep(0.02)
            members = self.look()
        deadline = time.monotonic() + 5.0
        while members and time.monotonic() < deadline:
            self.signal_all(members, signal.SIGKILL)
            time.sleep(0.02)
            members = self.look()


def _wait_leader(tree: _Tree, seconds: float, fd: int | None) -> bool:
    """Wait at most `seconds` for the leader to exit; True when it has (and is reaped)."""
    if fd is not None:
        ready, _, _ = select.select([fd], [], [], max(0.0, seconds))
        if not ready:
            return False
    else:  # pragma: no cover - no pidfd (old kernel): poll
        end = time.monotonic() + seconds
        while not tree._reap(tree.leader) and time.monotonic() < end:
            time.sleep(0.02)
        return tree.returncode is not None
    return tree._reap(tree.leader) or tree.returncode is not None


def _read(path: Path, kept: int = OUTPUT_KEPT) -> str:
    """The last `kept` bytes of an output file (from the start of a line when cut)."""
    try:
        with open(path, "rb") as f:
            size = f.seek(0, os.SEEK_END)
            f.seek(max(0, size - kept))
            data = f.read(kept)
    except OSError:
        return ""
    if size > kept:
        data = b"..." + data[data.find(b"\n") + 1:]
    return data.decode("utf-8", errors="replace")


def run_isolated(argv: Sequence[str], cwd: str | os.PathLike, limit: float,
                 memory_mb: int | None = None, env: Mapping[str, str] | None = None,
                 stdin_text: str | None = None, cpu_limit: float | None = None,
                 on_poll: Callable[[float], None] | None = None) -> Finished:
    """Run `argv` in `cwd` for at most `limit` seconds of wall-clock time, and, with
    `cpu_limit`, at most that many seconds of CPU time of its whole process tree.
    `on_poll(elapsed)` is called every POLL seconds while it runs (to read its output).

    Raises only OSError when the program cannot be started at all (missing, not
    executable); the caller turns that into a result.
    """
    argv = tuple(str(a) for a in argv)
    cwd = Path(cwd)
    out_path, err_path = cwd / ".stdout", cwd / ".stderr"
    preexec, late_limit = _memory_limit(memory_mb)
    become_subreaper()
    with open(out_path, "wb") as out, open(err_path, "wb") as err:
        t0 = time.monotonic()
        # started and registered under the lock: another run's look in between would see
        # itself alone and could take this new leader for one of its own escaped processes
        with _runs_lock:
            proc = subprocess.Popen(
                argv, cwd=cwd, stdout=out, stderr=err,
                stdin=subprocess.PIPE if stdin_text is not None else subprocess.DEVNULL,
                env=dict(env) if env is not None else None, start_new_session=True,
                preexec_fn=preexec, close_fds=True)
            tree = _Tree(proc.pid)
            _active[proc.pid] = tree
            stopped = tree.thread in _stopped
        if stopped:  # started after its caller was interrupted: ended at once
            tree.kill()
        stopped_by = None
        fd = None
        try:
            fd = _pidfd(proc.pid)
            _after_start(proc, late_limit, stdin_text)
            stopped_by = _watch(tree, fd, t0, t0 + max(0.0, limit), cpu_limit, on_poll)
        finally:
            _end(proc, tree, fd, stopped_by)
        wall = time.monotonic() - t0
    cpu = tree.cpu if sys.platform.startswith("linux") else None
    return Finished(argv=argv, returncode=proc.returncode if proc.returncode is not None else -9,
                    stdout=_read(out_path), stderr=_read(err_path), wall_time=wall,
                    killed_at_limit=stopped_by is not None, cpu_time=cpu, stopped_by=stopped_by)


def _memory_limit(memory_mb: int | None):
    """(a preexec_fn that sets the limit, or the limit to set just after the start)."""
    if not memory_mb:
        return None, None
    limit_bytes = int(memory_mb) * 1024 * 1024
    # preexec_fn is unsafe in a threaded process (Dask workers are): there the limit is
    # set with prlimit(2) right after the start instead.
    if threading.active_count() == 1:
        return (lambda: _limit_memory(limit_bytes)), None
    return None, limit_bytes


def _pidfd(pid: int) -> int | None:
    try:
        return os.pidfd_open(pid)
    except (AttributeError, OSError):  # pragma: no cover - old kernel
        return None


def _after_start(proc: subprocess.Popen, late_limit: int | None, stdin_text: str | None) -> None:
    """The memory limit of a threaded caller, and the standard input."""
    if late_limit is not None:
        try:
            resource.prlimit(proc.pid, resource.RLIMIT_AS, (late_limit, late_limit))
        except (ProcessLookupError, PermissionError, OSError):
            pass
    if stdin_text is not None:
        try:
            proc.stdin.write(stdin_text.encode())
            proc.stdin.close()
        except (BrokenPipeError, OSError):
            pass


def _watch(tree: "_Tree", fd: int | None, t0: float, deadline: float, cpu_limit: float | None,
           on_poll: Callable[[float], None] | None) -> str | None:
    """Wait for the leader to end, or a limit: None, or which limit stopped it."""
    discovered = time.monotonic() - DISCOVER  # the first look reads all of /proc
    polled = cpu_limit is not None or on_poll is not None
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            return "backstop" if cpu_limit is not None else "wall"
        if _wait_leader(tree, min(left, POLL) if polled else left, fd):
            return None
        if on_poll is not None:
            on_poll(time.monotonic() - t0)
        if cpu_limit is None:  # the wall clock needs no look until the end
            continue
        everything = time.monotonic() - discovered >= DISCOVER
        discovered = time.monotonic() if everything else discovered
        tree.look(everything)
        if tree.cpu >= cpu_limit:
            return "cpu"


def _end(proc: subprocess.Popen, tree: "_Tree", fd: int | None, stopped_by: str | None) -> None:
    """The leader is gone, or the limit is reached, or the caller was interrupted
    (KeyboardInterrupt, ...): what is left of the tree ends with it, never leaks."""
    try:
        # at the CPU limit at once: every thread would go on using CPU time in the
        # grace (a plan printed then would not count anyway: the run timed out)
        tree.end(0.0 if stopped_by == "cpu" else TERM_GRACE)
    finally:
        if fd is not None:
            os.close(fd)
        with _runs_lock:
            _active.pop(proc.pid, None)
        if tree.returncode is not None:
            proc.returncode = tree.returncode
        else:  # pragma: no cover - reaped elsewhere: ask Popen
            try:
                proc.wait(timeout=5)
            except (subprocess.TimeoutExpired, ChildProcessError):
                pass


__all__ = ["Finished", "run_isolated", "stop_runs", "release", "grace_for", "cpu_backstop", "tail", "become_subreaper",
           "CLOCKS", "OUTPUT_KEPT"]
