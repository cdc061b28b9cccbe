"""The processes of this machine as /proc tells them: parent, group, session, state and
CPU times, read without a library (what `isolate` needs to follow a planner's whole tree)."""

from __future__ import annotations

import os

import attrs

_TICK = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100


@attrs.frozen
class ProcInfo:
    ppid: int
    pgid: int
    sid: int
    zombie: bool
    cpu: float  # own user + system time
    waited: float  # user + system time of the children it has reaped


def read_stat(pid: int) -> ProcInfo | None:
    """One process's parent, group, session, state and CPU times; None when it is gone."""
    try:
        fd = os.open(f"/proc/{pid}/stat", os.O_RDONLY)
    except OSError:
        return None
    try:
        stat = os.read(fd, 4096)
    except OSError:
        return None
    finally:
        os.close(fd)
    fields = stat[stat.rfind(b")") + 2:].split()  # after "pid (comm) "
    if len(fields) < 15:
        return None
    try:
        return ProcInfo(int(fields[1]), int(fields[2]), int(fields[3]), fields[0] in (b"Z", b"X"),
                     (int(fields[11]) + int(fields[12])) / _TICK,
                     (int(fields[13]) + int(fields[14])) / _TICK)
    except ValueError:  # pragma: no cover - a malformed line
        return None


def proc_table(pids=None) -> dict[int, ProcInfo]:
    """The processes `pids` (default: every process of /proc) that exist (empty off Linux)."""
    if pids is None:
        try:
            pids = [int(name) for name in os.listdir("/proc") if name.isdigit()]
        except OSError:  # pragma: no cover - not Linux
            return {}
    table = {}
    for pid in pids:
        info = read_stat(pid)
        if info is not None:
            table[pid] = info
    return table


def rusage_cpu(usage) -> float:
    return usage.ru_utime + usage.ru_stime


__all__ = ["ProcInfo", "read_stat", "proc_table", "rusage_cpu"]
