"""The `nextflap` backend: NextFLAP, built by `gisdsl planners install nextflap` as the
standalone program `gisdsl-nextflap` (the up-nextflap sources with gisdsl's command-line
driver; never the Python extension inside gisdsl).

`gisdsl-nextflap DOMAIN PROBLEM --timeout T --deadline T [--anytime]`: the first plan that
NextFLAP's Z3 check accepts ends the run (as up-nextflap's solve()); `--anytime` prints each
shorter plan until the time runs out, and the last one counts. `--timeout` is NextFLAP's
own limit, in CPU time (its clock()); `--deadline` is wall-clock time, after which the
program ends itself, keeping the plans it printed (the isolation's hard limit, a little
later, is the backstop).
Measured on GPP problems, see docs/planners.md.
"""

from __future__ import annotations

from gisdsl.planners.interface import Capabilities, ProcessBackend
from gisdsl.planners.results import Reading, Status
from gisdsl.planners.installed import InstalledProgram
from gisdsl.planners.isolate import Finished, last_line

# gisdsl-nextflap's exit codes (patches/nextflap-command-line-driver.patch)
EXIT_PLAN, EXIT_ERROR, EXIT_USAGE, EXIT_NO_PLAN, EXIT_TIMEOUT = 0, 1, 2, 3, 4
# the grounder's error when the relaxed reachability analysis reaches none of the goals
# (grounder.cpp); measured on product_a without an item's position: exit 1 within 0.1 s
GOALS_UNREACHABLE = "Goals not reached"


class NextflapBackend(InstalledProgram, ProcessBackend):
    """The installed `gisdsl-nextflap` program."""

    name = "nextflap"
    install_name = "nextflap"
    # Measured on GPP problems (docs/planners.md): the numeric `travel_time` fluent, 0.1
    # durations and predicates of 12 arguments (the grippers site's 5-parent joins) all plan.
    capabilities = Capabilities(whole_durations=False, anytime=True, numeric_fluents=True)
    description = ("NextFLAP (aiplan4eu/up-nextflap C++ sources, gisdsl's command-line "
                   "driver), built by gisdsl planners install nextflap")

    @property
    def version(self) -> str:
        return f"NextFLAP {InstalledProgram.version.fget(self)}" if self.manifest() else "?"

    def command(self, domain, problem, timeout, seed, workdir, anytime, memory_mb):
        argv = [self.executable(), str(domain), str(problem), "--timeout", f"{timeout:g}",
                "--deadline", f"{timeout:g}"]
        return argv + (["--anytime"] if anytime else [])

    def interpret(self, run: Finished, workdir, timeout, anytime) -> Reading:
        if run.returncode == EXIT_PLAN:
            plans = self.plans(run, workdir, anytime)
            if not plans:
                return Reading(Status.ERROR, message="NextFLAP exited 0 without a plan")
            return Reading(Status.SOLVED, plans)
        reason = last_line(run.stderr)
        if run.returncode == EXIT_TIMEOUT:
            return Reading(Status.TIMEOUT, message=reason or "NextFLAP ran out of time")
        if run.returncode == EXIT_NO_PLAN:
            return Reading(Status.ERROR, message="NextFLAP's search ended without a plan (not a "
                           "proof that none exists)")
        if run.returncode == EXIT_ERROR and GOALS_UNREACHABLE in run.stderr:
            return Reading(Status.UNSOLVABLE, message="NextFLAP's grounding reached no goal "
                           "(relaxed reachability: a goal cannot be reached)")
        if run.returncode == EXIT_ERROR:
            return Reading(Status.ERROR, message=reason or "NextFLAP reported an error")
        if run.returncode == EXIT_USAGE:
            return Reading(Status.CRASHED,
                           message=f"gisdsl-nextflap refused its arguments: {reason}")
        return Reading(Status.CRASHED, message=f"NextFLAP exited with code {run.returncode}"
                       + (f": {reason}" if reason else ""))


__all__ = ["NextflapBackend"]
