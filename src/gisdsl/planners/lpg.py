"""The `lpg` backend: the static LPG-td 1.4 binary inside up-lpg, run directly (its
unified-planning wrapper misreads LPG's `[1.0000])` plan lines), on the partial-join form
of the PDDL (it reads predicates of at most 8 arguments)."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import attrs

from gisdsl.emit.document import Domain, Problem
from gisdsl.planners.interface import Capabilities, PlanFiles, ProcessBackend
from gisdsl.planners.isolate import Finished, last_line
from gisdsl.planners.narrow import narrow_texts, overflowing
from gisdsl.planners.packaged import CachedLookup, dist_version, executable_file, package_dir
from gisdsl.planners.results import Reading, Status

# LPG-td 1.4 numbers a ground atom in a 32-bit int, sum(arg_k * N**(a-1-k)) with N its
# constants (planners/narrow.py): a predicate of arity a overflows once N**a > 2**31, and a
# negative number crashes it (SIGSEGV in insert_bit_in_bit_table, from
# init_instantiated_facts_table, before it prints a line). So `prepare` gives it the narrow
# form: every static predicate too wide for the site split into narrow ones. The partial
# joins (`max_arguments`) stay: they keep the join actions' parameter lists short.
LPG_SAFE_ARITY = 8

# LPG-td's default search counts, for a candidate action, its mutexes with the no-ops of
# facts it adds itself (`mutex_and_additive_effects`). Every agent action of the GPP
# deletes its agent's `not_acting` at start and adds it back at end; on the published site
# that scores navigations a plan needs as unreachable (1e7) and the local search gives up
# on every situation. `-no_mutex_with_additive_effects` leaves those out: the main problem
# and the situations then plan within a second (docs/planners.md, "lpg"). The search only:
# every plan is still checked by VAL against the files as compiled.
SEARCH_OPTIONS = ("-no_mutex_with_additive_effects",)


def max_predicate_arity(domain: Domain | None) -> int:
    """The largest number of parameters of a predicate declared in the domain."""
    return max((len(p.parameters) for p in domain.predicates), default=0) if domain else 0


def max_action_parameters(domain: Domain | None) -> int:
    """The largest number of parameters of an action of the domain."""
    return max((len(a.parameters) for a in domain.actions), default=0) if domain else 0


def count_objects(problem: Problem | None) -> int:
    """How many objects a problem declares in its `(:objects ...)`."""
    return sum(len(names) for names, _ in problem.objects) if problem else 0


def read_files(domain: Path, problem: Path) -> tuple[Domain | None, Problem | None]:
    """The files LPG was given (a site's GPP or hand-written PDDL), read by the one reader;
    None for one that does not read (a crash message must not fail on a planner's input)."""
    from gisdsl.diagnostics import GisError
    from gisdsl.emit.reader import read_domain, read_problem

    out = []
    for path, read in ((domain, read_domain), (problem, read_problem)):
        try:
            out.append(read(path.read_text(errors="replace"), str(path)))
        except (GisError, OSError):
            out.append(None)
    return out[0], out[1]


def lpg_segfault_cause(domain: Domain | None, problem: Problem | None) -> str:
    """What is known about an LPG-td segfault on this domain and problem: the predicates
    whose atom numbers overflow its int (those left after the narrow form: ones an action
    changes)."""
    wide = overflowing(domain, problem) if domain and problem else []
    objects = count_objects(problem)
    if not wide:
        return (f"the problem has {objects} objects and no predicate too wide for LPG-td's "
                f"atom numbers: a crash of another cause (docs/planners.md)")
    names = ", ".join(f"{name} ({arity} arguments)" for name, arity in wide[:3])
    return (f"with {objects} objects, LPG-td's 32-bit atom numbers overflow for {names}, "
            f"which the narrow form cannot split (an action changes it, or no argument tells "
            f"its facts apart); use kairos (docs/planners.md)")


class LpgBackend(CachedLookup, ProcessBackend):
    """`lpg -o DOMAIN -f PROBLEM -n 1 -seed N -cputime T -out plan.txt` (up-lpg's binary)."""

    name = "lpg"
    capabilities = Capabilities(whole_durations=False, anytime=True, numeric_fluents=True,
                                max_arguments=LPG_SAFE_ARITY)
    description = "LPG-td 1.4 (the static binary shipped by up-lpg), run directly"
    plan_file = "plan.txt"

    def locate(self) -> str | None:
        folder = package_dir("up_lpg")
        found = executable_file(folder / "lpg") if folder else None
        return found or shutil.which("lpg-td")

    def missing_reason(self) -> str:
        if package_dir("up_lpg") is None:
            return "up-lpg is not installed (pip install up-lpg), and no lpg-td on PATH"
        return "the lpg binary inside up_lpg is missing or not executable"

    def ask_version(self) -> str:
        text = ""
        try:
            done = subprocess.run([self.executable()], capture_output=True, text=True, timeout=10)
            text = done.stdout + done.stderr
        except (OSError, subprocess.SubprocessError):
            pass
        m = re.search(r"LPG-td-([\d.]+)", text)
        wrapper = dist_version("up-lpg")
        version = f"LPG-td {m.group(1)}" if m else "LPG-td"
        return version + (f" (up-lpg {wrapper})" if wrapper else "")

    def prepare(self, domain: Path, problem: Path, workdir: Path) -> tuple[Path, Path]:
        """The narrow form when a static predicate is too wide for LPG-td's atom numbers
        (`planners.narrow`); the plan keeps the actions of the files as given."""
        narrow = narrow_texts(domain.read_text(errors="replace"),
                              problem.read_text(errors="replace"))
        if narrow is None:
            return domain, problem
        narrow_domain, narrow_problem = workdir / "lpg-domain.pddl", workdir / "lpg-problem.pddl"
        narrow_domain.write_text(narrow[0])
        narrow_problem.write_text(narrow[1])
        return narrow_domain, narrow_problem

    def command(self, domain, problem, timeout, seed, workdir, anytime, memory_mb):
        return [self.executable(), "-o", str(domain), "-f", str(problem),
                "-n", "1000" if anytime else "1", "-seed", str(seed),
                "-cputime", f"{timeout:g}", "-out", self.plan_file, *SEARCH_OPTIONS]

    def explain(self, reading: Reading, domain: Path, problem: Path) -> Reading:
        if reading.status is Status.CRASHED and "SIGSEGV" in reading.message:
            return attrs.evolve(reading, message=reading.message + "; " + lpg_segfault_cause(
                *read_files(domain, problem)))
        return reading

    def plan_source(self, workdir: Path, anytime: bool) -> PlanFiles:
        return PlanFiles(self._plan_files, refuse="no solution")

    def _plan_files(self, workdir: Path) -> list[Path]:
        """-out FILE: FILE_K.SOL is the K-th plan (each better than the last), FILE the
        last one again (read only when there is no numbered one)."""
        numbered = []
        for p in workdir.glob(self.plan_file + "_*.SOL"):
            m = re.search(r"_(\d+)\.SOL$", p.name)
            if m:
                numbered.append((int(m.group(1)), p))
        if numbered:
            return [p for _, p in sorted(numbered)]
        exact = workdir / self.plan_file
        return [exact] if exact.is_file() else []

    def interpret(self, run: Finished, workdir, timeout, anytime) -> Reading:
        out = run.stdout + "\n" + run.stderr
        plans = self.plans(run, workdir, anytime)
        if plans:
            return Reading(Status.SOLVED, plans)
        if "Goals of the planning problem can not be reached" in out:
            return Reading(Status.UNSOLVABLE,
                           message="LPG: the goals cannot be reached (relaxed reachability)")
        if "Max time exceeded" in out:
            return Reading(Status.TIMEOUT, message="LPG: max time exceeded (-cputime)")
        if "Problem size too large" in out:
            return Reading(Status.ERROR, message="LPG: problem size too large for its compiled-in "
                           "limits (MAX_PLAN_LENGTH)")
        # not its warnings: "parameter ?THING of op RELEASE_TOOL has unknown or empty type
        # TOOL. skipping op" is a site without tools, which LPG plans on all the same
        line = next((ln for ln in out.splitlines() if not ln.lstrip().lower().startswith(
            "warning") and re.search(r"syntax error|parse error|undeclared|unknown", ln, re.I)),
            None)
        if line is not None:
            return Reading(Status.ERROR, message=f"LPG rejects the input: {line.strip()[:200]}")
        if "search limit exceeded" in out:
            return Reading(Status.ERROR, message="LPG gave up after its restarts without a plan")
        if run.returncode == 0:
            return Reading(Status.ERROR, message="LPG exited 0 without a plan")
        return Reading(Status.CRASHED, message=f"LPG exited with code {run.returncode}: "
                       f"{last_line(out)}")


__all__ = ["LpgBackend", "LPG_SAFE_ARITY", "SEARCH_OPTIONS", "lpg_segfault_cause", "max_predicate_arity",
           "max_action_parameters", "count_objects", "read_files"]
