"""The `tfd` backend: Temporal Fast Downward 0.4, built by `gisdsl planners install tfd`.

TFD is three stages (the Python translator, `preprocess`, `search`); `tfd_driver.py` runs
them as one command under one deadline, with the interpreter that runs gisdsl (the
translator is the Python 3 port of the `porting_python3_2ndattemp` branch). The search
gets the published study's settings (`y Y e r O 1 C 1 b`: the first plan ends it);
`--anytime` adds TFD's `a` and the best plan at the deadline counts. Measured on GPP
problems, see docs/planners.md.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from gisdsl.planners.interface import Capabilities, PlanFiles, PrepareError, ProcessBackend
from gisdsl.planners.results import Reading, Status
from gisdsl.planners.installed import InstalledProgram
from gisdsl.planners.isolate import Finished, last_line
from gisdsl.planners.plans import Plan
from gisdsl.planners.stream import PlanStream
from gisdsl.planners import tfd_driver

DRIVER = Path(tfd_driver.__file__)
# The translator's own words when it proves the goal unreachable (relaxed reachability, or a
# goal atom that is false and never added); it then writes a task that search cannot solve.
_UNREACHABLE = re.compile(r"No relaxed solution|False atom in goal")


PLAN_FILES = PlanFiles(tfd_driver.plan_files)


def best_plan(workdir: Path) -> Plan | None:
    """The best plan TFD wrote into `workdir` (its plan stream read at once: a file cut
    short by the deadline is passed over for the one before it), or None."""
    stream = PlanStream(PLAN_FILES, workdir)
    stream.read_files(final=True, clean=True)
    return stream.found[-1].plan if stream.found else None


def _driver_reason(stderr: str) -> str:
    """The driver's last `gisdsl-tfd:` line: which stage ended the run, and how."""
    lines = [ln.split("gisdsl-tfd:", 1)[1].strip() for ln in stderr.splitlines()
             if "gisdsl-tfd:" in ln]
    return lines[-1] if lines else ""


def _traceback_line(stderr: str) -> str:
    """The exception line of a Python traceback (the translator's), if there is one."""
    if "Traceback (most recent call last)" not in stderr:
        return ""
    for line in reversed(stderr.splitlines()):
        if re.match(r"^[A-Za-z_][\w.]*(Error|Exception)\b", line.strip()):
            return line.strip()[:300]
    return ""


class TfdBackend(InstalledProgram, ProcessBackend):
    """`python tfd_driver.py --translate ... --deadline T DOMAIN PROBLEM` on the installed
    TFD (see tfd_driver: one deadline for the three stages)."""

    name = "tfd"
    install_name = "tfd"
    program_key = "search"
    # Measured on GPP problems (docs/planners.md): the numeric `travel_time` fluent, 0.1
    # durations and predicates of 12 arguments (the grippers site's 5-parent joins) all plan.
    capabilities = Capabilities(whole_durations=False, anytime=True, numeric_fluents=True)
    description = ("Temporal Fast Downward 0.4 (roveri-marco/tfd, Python 3 translator), "
                   "built by gisdsl planners install tfd")

    def __init__(self, options: tuple[str, ...] | None = None):
        self.options = tuple(options) if options else tfd_driver.STUDY_OPTIONS

    @property
    def version(self) -> str:
        return f"TFD 0.4 {InstalledProgram.version.fget(self)}" if self.manifest() else "?"

    def command(self, domain, problem, timeout, seed, workdir, anytime, memory_mb):
        paths = {key: self.installed_path(key) for key in ("translate", "preprocess", "search")}
        if None in paths.values():  # removed between available() and here
            raise PrepareError(self.missing_reason())
        argv = [sys.executable, str(DRIVER), "--translate", str(paths["translate"]),
                "--preprocess", str(paths["preprocess"]), "--search", str(paths["search"]),
                "--deadline", f"{timeout:g}"]
        if anytime:
            argv.append("--anytime")
        if self.options != tfd_driver.STUDY_OPTIONS:
            argv += [f"--option={o}" for o in self.options]
        return argv + [str(domain), str(problem)]

    def plan_source(self, workdir: Path, anytime: bool) -> PlanFiles:
        return PLAN_FILES

    def interpret(self, run: Finished, workdir, timeout, anytime) -> Reading:
        reason = _driver_reason(run.stderr)
        if run.returncode == tfd_driver.EXIT_PLAN:
            plans = self.plans(run, workdir, anytime)
            if not plans:
                return Reading(Status.ERROR,
                               message="TFD wrote a plan file without a readable plan")
            note = reason if reason.startswith("deadline") else ""
            return Reading(Status.SOLVED, plans, note)
        if run.returncode == tfd_driver.EXIT_NO_PLAN:
            if _UNREACHABLE.search(run.stdout):
                return Reading(Status.UNSOLVABLE, message="TFD's translator proved the goal "
                               "unreachable (relaxed reachability)")
            return Reading(Status.ERROR, message="TFD's search ended without a plan (it is "
                           "incomplete for temporal problems: not a proof that none exists)")
        if run.returncode == tfd_driver.EXIT_DEADLINE:
            return Reading(Status.TIMEOUT,
                           message=f"TFD: {reason}" if reason else "TFD ran out of time")
        if run.returncode == tfd_driver.EXIT_STAGE_FAILED:
            detail = _traceback_line(run.stderr)
            message = f"TFD: {reason}" if reason else "a TFD stage failed"
            return Reading(Status.ERROR, message=message + (f": {detail}" if detail else ""))
        if run.returncode == tfd_driver.EXIT_USAGE:
            return Reading(Status.CRASHED, message=f"the TFD driver refused its arguments: "
                           f"{last_line(run.stderr)}")
        return Reading(Status.CRASHED, message=f"TFD exited with code {run.returncode}: "
                       f"{reason or last_line(run.stderr + run.stdout)}")


__all__ = ["TfdBackend", "best_plan"]
