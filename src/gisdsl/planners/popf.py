"""POPF and OPTIC, the two planners of the POPF family, as gisdsl builds them
(`gisdsl planners install popf optic`). They share their command line (`PLANNER [flags]
DOMAIN PROBLEM`) and their output: a plan block after `;;;; Solution Found`, `;; Problem
unsolvable!` (exit 1) when the search space is exhausted.

Neither has a time limit of its own: the deadline is the hard kill of the isolation, at
exactly the timeout (no grace: a plan counts only when it is printed within the deadline,
the "first plan within the deadline" of the published study; the plan stream keeps it
through the kill). OPTIC is anytime: without
`-N` it prints each better plan (`; Plan found with metric ...`) until it has proved the
last one optimal or the deadline kills it; gisdsl's default runs it with `-N` (first plan),
`--anytime` without. POPF prints one plan and stops.

Capabilities are measured on GPP problems (docs/planners.md): both read the typed domains,
decimal durations and predicates of 12 arguments, and plan with the numeric `travel`
fluents.
"""

from __future__ import annotations

import re

from gisdsl.planners.interface import Capabilities, ProcessBackend, limit_message
from gisdsl.planners.results import Reading, Status
from gisdsl.planners.installed import InstalledProgram
from gisdsl.planners.isolate import Finished, last_line

# not at the start of a line: the search's progress (`b (13.000 | 11.001)...`) precedes it
_SOLVED = re.compile(r";;;; Solution Found")
_UNSOLVABLE = ";; Problem unsolvable!"
# the VAL parser inside both: "Errors: 2, warnings: 0" and located messages before it
_PARSE_ERRORS = re.compile(r"^Errors:\s*(\d+),\s*warnings:\s*\d+", re.MULTILINE)
_LOCATED_ERROR = re.compile(r"line: \d+: Error:")  # `domain.pddl: line: 3: Error: Syntax error ...`
_UNSUPPORTED = re.compile(r"(?i)(not (currently )?(supported|handled)|cannot handle|"
                          r"unsupported|Unrecognised command-line switch)[^\n]*")


class PopfFamilyBackend(InstalledProgram, ProcessBackend):
    """`PLANNER [flags] DOMAIN PROBLEM`, killed at the deadline; the last complete plan
    printed within it counts."""

    name = ""
    install_name = ""
    flags: tuple[str, ...] = ()
    anytime_flags: tuple[str, ...] | None = None
    description = ""

    def hard_limit(self, timeout: float) -> float:
        return timeout  # no own time limit: the deadline is the kill

    def command(self, domain, problem, timeout, seed, workdir, anytime, memory_mb):
        flags = self.anytime_flags if anytime and self.anytime_flags is not None else self.flags
        return [self.executable(), *flags, str(domain), str(problem)]

    def limit_message(self, run: Finished, timeout: float) -> str:
        if run.stopped_by != "wall":
            return limit_message(run, timeout)
        return (f"no plan within the deadline of {timeout:g} s (killed at it: {self.name} has "
                f"no time limit of its own; wall {run.wall_time:.1f} s)")

    def interpret(self, run: Finished, workdir, timeout, anytime) -> Reading:
        out = run.stdout
        plans = self.plans(run, workdir, anytime)
        if plans:
            return Reading(Status.SOLVED, plans)
        if _SOLVED.search(out) or (anytime and "; Plan found" in out):
            return Reading(Status.ERROR, message=f"{self.name} reported a plan but printed none")
        if _UNSOLVABLE in out:
            return Reading(Status.UNSOLVABLE, message=f"{self.name} exhausted its search "
                           "space (;; Problem unsolvable!)")
        text = out + "\n" + run.stderr
        errors = _PARSE_ERRORS.search(text)
        if errors and int(errors.group(1)) > 0:
            first = next((ln.strip() for ln in text.splitlines() if _LOCATED_ERROR.search(ln)), "")
            return Reading(Status.ERROR, message=f"{self.name} rejects the PDDL "
                           f"({errors.group(1)} parse errors)"
                           + (f": {first[:200]}" if first else ""))
        unsupported = _UNSUPPORTED.search(text)
        if unsupported:
            return Reading(Status.ERROR, message=f"{self.name} does not support this PDDL: "
                           f"{unsupported.group(0)[:200]}")
        if run.returncode == 0:
            return Reading(Status.ERROR, message=f"{self.name} exited 0 without a plan"
                           + (f": {last_line(text)}" if last_line(text) else ""))
        return Reading(Status.CRASHED, message=f"{self.name} failed with exit code {run.returncode}"
                       + (f": {last_line(text)}" if last_line(text) else ""))


class PopfBackend(PopfFamilyBackend):
    name = "popf"
    install_name = "popf"
    # Measured on GPP problems (docs/planners.md).
    capabilities = Capabilities(whole_durations=False, anytime=False, numeric_fluents=True)
    description = ("POPF (fmrico/popf humble-devel, PlanSys2's planner), built by gisdsl; "
                   "first plan within the deadline")


class OpticBackend(PopfFamilyBackend):
    name = "optic"
    install_name = "optic"
    flags = ("-N",)  # first plan, no optimisation of plan quality (the published setting)
    anytime_flags = ()  # keeps improving the plan until the deadline
    capabilities = Capabilities(whole_durations=False, anytime=True, numeric_fluents=True)
    description = ("OPTIC (roveri-marco/optic, Clp build), built by gisdsl; -N: first plan "
                   "within the deadline (--anytime: improves it until the deadline)")


__all__ = ["PopfFamilyBackend", "PopfBackend", "OpticBackend"]
