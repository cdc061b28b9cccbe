"""Run one planner process so that it can neither hang nor take its caller down.

Every run has its own process group (`start_new_session=True`) and working directory,
argument lists and no shell, output into files (no pipe can fill up), a hard wall-clock
limit after which the whole group gets SIGTERM and, a moment later, SIGKILL, and an
optional address-space limit. After the leader exits, whatever it left running in its
group is killed too.
"""

from __future__ import annotations

import os
import resource
import select
import signal
import subprocess
import threading
import time
from pathlib import Path
from typing import Mapping, Sequence

import attrs

TAIL_CHARS = 2000
TERM_GRACE = 1.0  # seconds between SIGTERM and SIGKILL


def grace_for(timeout: float) -> float:
    """How long past its own timeout flag a planner may run before the hard kill:
    enough to print the plan it has, never more than a few seconds."""
    return min(5.0, 1.0 + 0.05 * timeout)


@attrs.frozen
class Finished:
    """How a process ended: exit code (negative: killed by that signal), its output, the
    wall-clock time, and whether the hard limit killed it."""

    argv: tuple[str, ...]
    returncode: int
    stdout: str
    stderr: str
    wall_time: float
    killed_at_limit: bool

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


def _kill_group(pgid: int, sig: int) -> bool:
    """Send `sig` to the group; False when no process of the group is left."""
    try:
        os.killpg(pgid, sig)
        return True
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - a group we cannot signal is not ours
        return False


def _group_alive(pgid: int) -> bool:
    """Does the group still have a live (not zombie) member? Zombies count as gone: an
    orphan's zombie waits for init, which may be slow to reap it."""
    if not _kill_group(pgid, 0):
        return False
    proc = Path("/proc")
    if not proc.is_dir():  # pragma: no cover - not Linux: trust kill(0)
        return True
    for entry in proc.iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rfind(")") + 2:].split()  # after "pid (comm) "
        if len(fields) > 2 and fields[2] == str(pgid) and fields[0] not in ("Z", "X"):
            return True
    return False


def _end_group(proc: subprocess.Popen, pgid: int) -> None:
    """SIGTERM the group, SIGKILL what is left after TERM_GRACE, reap the leader."""
    if _kill_group(pgid, signal.SIGTERM):
        deadline = time.monotonic() + TERM_GRACE
        while time.monotonic() < deadline:
            if proc.poll() is not None and not _group_alive(pgid):
                break
            time.sleep(0.02)
        _kill_group(pgid, signal.SIGKILL)
    try:
        proc.wait(timeout=5)
    except subprocess.TimeoutExpired:  # pragma: no cover - SIGKILL cannot be ignored
        pass


def _wait(proc: subprocess.Popen, limit: float) -> bool:
    """Wait for the leader to exit, at most `limit` seconds; False on the limit. A pidfd
    wakes up the moment the process exits (Popen.wait(timeout) polls every 50 ms)."""
    try:
        fd = os.pidfd_open(proc.pid)
    except (AttributeError, OSError):
        try:
            proc.wait(timeout=limit)
            return True
        except subprocess.TimeoutExpired:
            return False
    try:
        ready, _, _ = select.select([fd], [], [], limit)
    finally:
        os.close(fd)
    if not ready:
        return False
    proc.wait()
    return True


def _read(path: Path) -> str:
    try:
        return path.read_bytes().decode("utf-8", errors="replace")
    except OSError:
        return ""


def run_isolated(argv: Sequence[str], cwd: str | os.PathLike, limit: float,
                 memory_mb: int | None = None, env: Mapping[str, str] | None = None,
                 stdin_text: str | None = None) -> Finished:
    """Run `argv` in `cwd` for at most `limit` seconds of wall-clock time.

    Raises only OSError when the program cannot be started at all (missing, not
    executable); the caller turns that into a result.
    """
    argv = tuple(str(a) for a in argv)
    cwd = Path(cwd)
    out_path, err_path = cwd / ".stdout", cwd / ".stderr"
    preexec = None
    late_limit = None
    if memory_mb:
        limit_bytes = int(memory_mb) * 1024 * 1024
        # preexec_fn is unsafe in a threaded process (Dask workers are): there the limit is
        # set with prlimit(2) right after the start instead.
        if threading.active_count() == 1:
            preexec = lambda: _limit_memory(limit_bytes)  # noqa: E731
        else:
            late_limit = limit_bytes
    with open(out_path, "wb") as out, open(err_path, "wb") as err:
        t0 = time.monotonic()
        proc = subprocess.Popen(
            argv, cwd=cwd, stdout=out, stderr=err,
            stdin=subprocess.PIPE if stdin_text is not None else subprocess.DEVNULL,
            env=dict(env) if env is not None else None, start_new_session=True,
            preexec_fn=preexec, close_fds=True)
        pgid = proc.pid  # a new session: the leader's pid is the group id
        killed = False
        try:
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
            if not _wait(proc, max(0.0, limit)):
                killed = True
                _end_group(proc, pgid)
        finally:
            if proc.returncode is None:  # interrupted (KeyboardInterrupt, ...): never leak
                _end_group(proc, pgid)
            elif _group_alive(pgid):  # the leader is gone, what it started is not
                _end_group(proc, pgid)
        wall = time.monotonic() - t0
    return Finished(argv=argv, returncode=proc.returncode, stdout=_read(out_path),
                    stderr=_read(err_path), wall_time=wall, killed_at_limit=killed)


__all__ = ["Finished", "run_isolated", "grace_for", "tail"]
