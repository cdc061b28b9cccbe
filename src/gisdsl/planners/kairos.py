"""The `kairos` backend, gisdsl's default planner: the native binary of kairos-planner,
`kairos DOMAIN PROBLEM --timeout S --no-anytime --threads 1 --seed N` (measured on GPP
problems, see docs/planners.md).

Anytime, kairos writes each better plan to a file of its own (`--output plan`: `plan.1`,
`plan.2`, ...) the moment it finds it, which is the plan stream then: its standard output,
a file to gisdsl, is written only when kairos flushes it, so most improving plans were read
at the kill, and timed there."""

from __future__ import annotations

import importlib.metadata
import re
import shutil
import subprocess
import sys
from pathlib import Path

from gisdsl.planners.interface import STDOUT, Capabilities, PlanFiles, ProcessBackend
from gisdsl.planners.isolate import Finished
from gisdsl.planners.packaged import CachedLookup, dist_version, executable_file, first_line
from gisdsl.planners.plans import FoundPlan, Plan
from gisdsl.planners.results import Reading, Status

PLAN_FILE = "plan"  # anytime: --output plan, one file per improving plan

KAIROS_EXIT = {
    10: (Status.UNSOLVABLE, "kairos proved that no plan exists"),
    11: (Status.TIMEOUT, "kairos ran out of time"),
    12: (Status.MEMORY, "kairos ran out of memory"),
    13: (Status.ERROR, "kairos does not support a feature of this PDDL"),
    14: (Status.ERROR, "kairos gave up: no plan found, and none of its engines could prove "
                       "that there is none"),
    2: (Status.ERROR, "kairos rejects the input"),
    1: (Status.CRASHED, "kairos had an internal error"),
}


class KairosBackend(CachedLookup, ProcessBackend):
    """`kairos DOMAIN PROBLEM --timeout S --no-anytime --threads 1 --seed N`."""

    name = "kairos"
    capabilities = Capabilities(whole_durations=False, anytime=True, numeric_fluents=True)
    description = "Kairos temporal/numeric planner (kairos-planner), native binary"

    def __init__(self, threads: int = 1):
        self.threads = threads

    def locate(self) -> str | None:
        beside = executable_file(Path(sys.executable).parent / "kairos")
        if beside:
            return beside
        on_path = shutil.which("kairos")
        if on_path:
            return on_path
        try:  # the script the wheel installed, wherever its scripts folder is
            dist = importlib.metadata.distribution("kairos-planner")
            for file in dist.files or ():
                if file.name == "kairos" and "bin" in file.parts:
                    found = executable_file(dist.locate_file(file))
                    if found:
                        return found
        except importlib.metadata.PackageNotFoundError:
            pass
        return None

    def missing_reason(self) -> str:
        if dist_version("kairos-planner") is None:
            return "kairos-planner is not installed (pip install kairos-planner)"
        return "the kairos binary is neither beside the Python interpreter nor on PATH"

    def ask_version(self) -> str:
        try:
            done = subprocess.run([self.executable(), "--version"], capture_output=True,
                                  text=True, timeout=10)
            m = re.search(r"(\d+\.\d+[\w.]*)", done.stdout)
            if m:
                return m.group(1)
        except (OSError, subprocess.SubprocessError):
            pass
        return dist_version("kairos-planner") or "?"

    def command(self, domain, problem, timeout, seed, workdir, anytime, memory_mb):
        argv = [self.executable(), str(domain), str(problem), "--timeout", f"{timeout:g}",
                "--anytime" if anytime else "--no-anytime", "--threads", str(self.threads),
                "--seed", str(seed)]
        if anytime:
            argv += ["--output", str(Path(workdir) / PLAN_FILE)]
        if memory_mb:
            argv += ["--memory", str(int(memory_mb))]
        return argv

    def plan_source(self, workdir: Path, anytime: bool):
        return PlanFiles(_plan_files) if anytime else STDOUT

    def interpret(self, run: Finished, workdir, timeout, anytime) -> Reading:
        plans = self.plans(run, workdir, anytime)
        if run.returncode == 0:
            if plans:
                return Reading(Status.SOLVED, plans)
            if _nothing_to_do(run.stdout, workdir):
                return Reading(Status.SOLVED, (FoundPlan(Plan(()), run.wall_time),))
            return Reading(Status.ERROR, message="kairos exited 0 without a plan")
        status, message = KAIROS_EXIT.get(run.returncode, (Status.CRASHED, "kairos failed"))
        detail = _kairos_reason(run.stderr)
        # at its own timeout (anytime) the best plan so far still counts: `kept_plans`
        return Reading(status, message=f"{message} (exit {run.returncode})"
                       + (f": {detail}" if detail else ""))


def _plan_files(workdir: Path) -> list[Path]:
    """`plan.K`, in the order kairos wrote them (each better than the one before)."""
    numbered = [(int(p.suffix[1:]), p) for p in Path(workdir).glob(PLAN_FILE + ".*")
                if p.suffix[1:].isdigit()]
    return [p for _, p in sorted(numbered)]


def _nothing_to_do(stdout: str, workdir) -> bool:
    """kairos' plan of no action (the goal holds at the start): `; makespan = 0`."""
    texts = [stdout] + [p.read_text(errors="replace")[:4096] for p in _plan_files(workdir)[:1]]
    return any(re.search(r"^;\s*makespan\s*=\s*0", t, re.MULTILINE) for t in texts)


def _kairos_reason(stderr: str) -> str:
    for line in stderr.splitlines():
        line = line.strip()
        if line.startswith(("error:", "note:")):
            return line[:300]
    return first_line(stderr)[:300]


__all__ = ["KairosBackend", "KAIROS_EXIT"]
